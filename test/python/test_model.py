"""The committed RL model: loads with weights_only=True, says how it was made, and passes
a small deterministic regression evaluation (fixed held-out seeds; the outcomes recorded
in models/ppo/regression.json by the command written there)."""

import json
import os

import pytest
import torch

from rl2.eval.evaluation import planner_factories
from rl2.learn.policy import load
from rl2.sim.episode import EpisodeResult, default_tasks, run_episode

MODEL_DIR = os.path.join(os.path.dirname(__file__), "..", "..", "models", "ppo")
MODEL = os.path.join(MODEL_DIR, "model.pt")


def test_model_loads_with_weights_only_and_is_documented():
    blob = torch.load(MODEL, map_location="cpu", weights_only=True)
    assert set(blob) >= {"state_dict", "config", "meta"}
    model = load(MODEL)
    assert sum(p.numel() for p in model.parameters()) > 1_000_000
    with open(os.path.join(MODEL_DIR, "model.json")) as f:
        meta = json.load(f)
    # the committed model's record: trained before the package split (rl2.train is now rl2.learn.train)
    assert meta["command"].startswith("python -m rl2.train") and "--seed" in meta["command"]
    assert meta["env_steps"] > 1_000_000 and 0 < meta["wall_s"] <= 2 * 3600 + 60
    assert "evaluation" in meta and "open_crossing" in meta["evaluation"]["summary"]


def _regression():
    with open(os.path.join(MODEL_DIR, "regression.json")) as f:
        return json.load(f)


def test_regression_evaluation_reproduces_recorded_outcomes():
    reg = _regression()
    tasks = {t.name: t for t in default_tasks(reg["pedestrians"])}
    rl = planner_factories(MODEL)["rl"]
    recorded = [EpisodeResult(**e) for e in reg["episodes"]]
    assert len(recorded) >= 8
    got = [run_episode(tasks[e.task], e.seed, "rl", rl) for e in recorded]
    same = sum(g.outcome == e.outcome for g, e in zip(got, recorded))
    # Same machine kind: identical. Elsewhere, float differences in the network may flip
    # a close call, so one differing outcome is tolerated, never fewer successes than
    # recorded minus one.
    assert same >= len(recorded) - 1, [(g.outcome, e.outcome) for g, e in zip(got, recorded)]
    succ = lambda rs: sum(r.outcome == "success" for r in rs)  # noqa: E731
    assert succ(got) >= succ(recorded) - 1
    assert succ(recorded) >= 0.8 * len(recorded)


def test_committed_safetensors_export_holds_the_checkpoints_weights():
    # the C++ LocalPlanner nodelet loads models/ppo/model.safetensors: it must be model.pt's
    # network exactly (regenerate: python -m rl2.learn.policy --export models/ppo/model.pt)
    import numpy as np

    from rl2 import _core
    from rl2.nav.observation import PolicyConfig
    from dataclasses import asdict
    model = load(os.path.join(MODEL_DIR, "model.pt"))
    tensors, meta = _core.read_safetensors(os.path.join(MODEL_DIR, "model.safetensors"))
    sd = {k: v for k, v in model.state_dict().items() if k.startswith(("actor.", "critic.")) or k == "log_std"}
    assert sorted(tensors) == sorted(sd)
    for k, v in sd.items():
        assert np.array_equal(tensors[k], v.numpy()), k
    assert {k: float(v) for k, v in meta.items()} == {k: float(v) for k, v in asdict(model.cfg).items()}
    assert set(meta) == set(asdict(PolicyConfig()))
