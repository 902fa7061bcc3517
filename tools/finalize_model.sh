#!/usr/bin/env bash
# Turns a finished training run into the committed model under models/ppo:
#   model.pt + model.json (from the run), progress.csv, the held-out evaluation of the actor
#   alone and under the crowd shield against DWA (eval.json, summary recorded in model.json under "evaluation") and the small
#   deterministic regression set that test/python/test_model.py replays.
#
#   tools/finalize_model.sh RUN_DIR DWA_JSON [EPISODES]
#
# RUN_DIR holds model.pt/model.json/progress.csv written by `python -m rl2.learn.train` (or
# model.pt/model.json/imitation.csv by `python -m rl2.learn.imitation`);
# DWA_JSON is `scripts/evaluate_planner --planners dwa --episodes N --out DWA_JSON` (DWA does
# not depend on the model, so it is run once). Needs the workspace sourced.
# Provenance (rl2.provenance: commit, dirty tree, code fingerprint, command, machine): model.json
# keeps the training's ("provenance", and each start's in "commands"), evaluate_planner adds the
# evaluation's ("evaluation"/"provenance"; eval.json and regression.json carry their own) and
# this script its own run under "finalize". A dirty tree is reported, not refused.
set -euo pipefail
RUN="${1:?run dir}"
DWA="${2:?DWA evaluation JSON}"
EPISODES="${3:-200}"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$REPO/models/ppo"
PY="${PYTHON:-python3}"
export OPENBLAS_NUM_THREADS=1

[ -f "$RUN/model.pt" ] || { echo "no $RUN/model.pt (is the run finished? else: python -m rl2.learn.train --export $RUN/checkpoint.pt $RUN)" >&2; exit 2; }
mkdir -p "$OUT"
cp "$RUN/model.pt" "$RUN/model.json" "$OUT/"
# progress.csv: PPO updates (rl2.learn.train); imitation.csv: DAgger iterations (rl2.learn.imitation, a
# fine-tune of a PPO model whose progress.csv stays)
for f in progress.csv imitation.csv; do
    if [ -f "$RUN/$f" ]; then cp "$RUN/$f" "$OUT/"; fi
done
"$PY" -m rl2.learn.policy --export "$OUT/model.pt"  # model.safetensors, for the C++ LocalPlanner nodelet
cd "$REPO"
# (models/ itself is dirty from here on: the new model is not committed yet; git_modified names it)
if [ -n "$(git --no-optional-locks status --porcelain --untracked-files=no -- . ':!models' 2>/dev/null)" ]; then
    echo "finalize_model: note: uncommitted changes outside models/; the evaluation's provenance records a dirty tree" >&2
fi
# rl: the actor alone (the paper's RL); rl-crowd: under the crowd shield, as move_base.launch
# planner:=rl and rl2 run it
"$PY" scripts/evaluate_planner --model models/ppo/model.pt --planners rl,rl-crowd --episodes "$EPISODES" --jobs 2 \
    --merge "$DWA" --out models/ppo/eval.json --record-in models/ppo/model.json
"$PY" scripts/evaluate_planner --model models/ppo/model.pt --planners rl --tasks open_crossing,supermarket \
    --episodes 5 --jobs 2 --out models/ppo/regression.json
"$PY" -m rl2.provenance --into models/ppo/model.json --key finalize -- tools/finalize_model.sh "$@"
