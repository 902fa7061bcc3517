"""The training environment, the Gymnasium wrapper and a short PPO smoke run."""

import csv
import json

import numpy as np
import pytest

from rl2.learn.crowd_env import CrowdNavEnv, StageConfig


def test_env_shapes_rewards_and_resets():
    env = CrowdNavEnv(StageConfig(robots=6, pedestrians=10, goal_distance=(2.0, 5.0), max_steps=40), seed=3)
    obs = env.reset()
    assert obs["scans"].shape == (6, 3, 360) and obs["scans"].dtype == np.float32
    assert np.all((obs["scans"] >= 0) & (obs["scans"] <= 1))
    assert obs["goal"].shape == (6, 2) and np.all(np.hypot(*obs["goal"].T) <= 3.1)
    outcomes = []
    for _ in range(120):
        obs, r, d, info = env.step(np.c_[np.full(6, 0.6), np.zeros(6)])
        outcomes += [i["outcome"] for i in info]
        assert r.shape == (6,) and d.shape == (6,) and np.all(np.isfinite(r))
    assert outcomes and set(outcomes) <= {"success", "collision", "timeout"}
    assert "timeout" in outcomes or "collision" in outcomes  # episodes end and robots are reset


def test_progress_reward_is_positive_toward_goal():
    env = CrowdNavEnv(StageConfig(robots=1, pedestrians=0, goal_distance=(3.0, 6.0), arena_boxes=0), seed=1)
    env.reset()
    # Face the sub-goal, then drive straight at it: 2.5 x the progress, no turn penalty.
    pose = env.world.true_poses[0]
    sub = env.subgoals()[0]
    env.world.reset_robot(0, np.array([pose[0], pose[1], np.arctan2(sub[1] - pose[1], sub[0] - pose[0])]))
    d0 = env.episodes[0].nav.distance(pose[0], pose[1])
    env.episodes[0].prev_dist = d0
    total = 0.0
    for _ in range(10):
        obs, r, d, info = env.step(np.array([[0.5, 0.0]]))
        total += r[0]
    p = env.world.true_poses[0]
    progress = d0 - env.episodes[0].nav.distance(p[0], p[1])
    assert progress > 0.2
    assert total == pytest.approx(2.5 * progress, rel=1e-4)


def test_gymnasium_wrapper():
    from gymnasium.utils.env_checker import check_env

    from rl2.learn.gym_env import CrowdNavGymEnv
    env = CrowdNavGymEnv(StageConfig(robots=1, pedestrians=5, max_steps=30))
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    with pytest.raises(ValueError, match="one robot"):
        CrowdNavGymEnv(StageConfig(robots=2))


def test_ppo_smoke_run_improves_return(tmp_path):
    from rl2.learn.policy import load
    from rl2.learn.train import main
    out = tmp_path / "run"
    assert main(["--total-steps", "40000", "--stages", "trivial", "--out", str(out), "--progress", "false",
                 "--seed", "3"]) == 0
    rows = list(csv.DictReader(open(out / "progress.csv")))
    first = np.mean([float(r["mean_return"]) for r in rows[:3]])
    last = np.mean([float(r["mean_return"]) for r in rows[-3:]])
    assert last > first + 1.5, (first, last)
    model = load(str(out / "model.pt"))  # weights_only=True
    assert model.cfg.beams == 360
    meta = __import__("json").load(open(out / "model.json"))
    assert meta["seed"] == 3 and meta["env_steps"] >= 40000 and "rl2.learn.train" in meta["command"]
    # A checkpoint exports to a loadable model with its provenance.
    from rl2.learn.train import export_checkpoint
    exported = export_checkpoint(str(out / "checkpoint.pt"), str(tmp_path / "exported"))
    assert exported["finished"] and exported["seed"] == 3
    assert meta["provenance"]["argv"][:3] == ["python", "-m", "rl2.learn.train"] and "--seed 3" in meta["provenance"]["command"]
    assert json.load(open(tmp_path / "exported" / "model.json"))["provenance"] == exported["provenance"]
    import torch
    again = load(str(tmp_path / "exported" / "model.pt"))
    for a, b in zip(model.state_dict().values(), again.state_dict().values()):
        torch.testing.assert_close(a, b)


def test_resume_overrides_given_flags_and_records_every_command(tmp_path):
    import json
    from rl2.learn.train import main
    out = tmp_path / "run"
    base = ["--stages", "trivial", "--worlds", "1", "--out", str(out), "--progress", "false", "--seed", "5"]
    assert main(["--total-steps", "2048"] + base) == 0
    rows_before = list(csv.reader(open(out / "progress.csv")))
    # a stale row, as a run stopped after its last checkpoint leaves it
    with open(out / "progress.csv", "a") as f:
        f.write(",".join(["99"] + rows_before[-1][1:]) + "\n")
    assert main(["--resume", str(out / "checkpoint.pt"), "--total-steps", "4096", "--proximity-penalty", "1.5"]) == 0
    meta = json.load(open(out / "model.json"))
    assert meta["config"]["proximity_penalty"] == 1.5 and meta["config"]["seed"] == 5  # given flag wins, rest kept
    assert [c["from_step"] for c in meta["commands"]] == [0, 2048]
    # each start records its provenance (rl2.provenance), the model.json the latest start's
    assert [c["provenance"]["argv"][3] for c in meta["commands"]] == ["--total-steps", "--resume"]
    assert meta["provenance"] == meta["commands"][-1]["provenance"] and len(meta["provenance"]["code_fingerprint"]) == 64
    assert "--proximity-penalty 1.5" in meta["commands"][1]["command"] and "--seed 5" in meta["command"]
    updates = [int(r[0]) for r in list(csv.reader(open(out / "progress.csv")))[1:]]
    assert updates == sorted(set(updates)) and 99 not in updates
    # the observation cannot change in a resumed run
    with pytest.raises(SystemExit, match="cannot change its observation"):
        main(["--resume", str(out / "checkpoint.pt"), "--frame-stride", "3"])


def test_resume_without_total_steps_keeps_the_checkpoints(tmp_path):
    """Resuming with only --resume continues to the checkpoint's total_steps (it used to
    take the flag's default and stop at once)."""
    import json
    from rl2.learn.train import main
    out = tmp_path / "run"
    base = ["--stages", "trivial", "--worlds", "1", "--out", str(out), "--progress", "false"]
    assert main(["--total-steps", "4096", "--max-hours", "0.0001"] + base) == 0  # stops after the first update
    first = json.load(open(out / "model.json"))["env_steps"]
    assert first < 4096
    assert main(["--resume", str(out / "checkpoint.pt"), "--max-hours", "0"]) == 0
    meta = json.load(open(out / "model.json"))
    assert meta["env_steps"] >= 4096 and meta["config"]["total_steps"] == 4096


def test_a_stage_draws_its_worlds_crowd_from_the_variant():
    orca = CrowdNavEnv(StageConfig(robots=2, pedestrians=10, crowd="orca"), seed=4)
    assert orca.settings.crowd.model == "orca" and orca.crowd_params == {"model": "orca"}
    draws = [CrowdNavEnv(StageConfig(robots=2, pedestrians=10, crowd="randomized"), seed=s).crowd_params for s in (1, 2)]
    assert draws[0]["robot_weight"] != draws[1]["robot_weight"]  # each world its own draw, from its seed
    assert 0.2 <= draws[0]["robot_weight"] <= 1.0
    assert CrowdNavEnv(StageConfig(robots=2, pedestrians=10), seed=4).crowd_params == {}
    obs = orca.reset()
    for _ in range(20):
        obs, r, d, info = orca.step(np.c_[np.full(2, 0.4), np.zeros(2)])
    assert np.all(np.isfinite(r))
    with pytest.raises(ValueError, match="unknown crowd 'nobody'"):
        CrowdNavEnv(StageConfig(robots=2, pedestrians=10, crowd="nobody"), seed=4)


def test_training_starts_from_init_weights_across_crowds(tmp_path):
    import torch
    from rl2.learn.policy import load
    from rl2.learn.train import main
    first = tmp_path / "first"
    base = ["--stages", "trivial", "--worlds", "2", "--progress", "false", "--seed", "6", "--total-steps", "2048"]
    assert main(base + ["--out", str(first)]) == 0
    start = load(str(first / "model.pt"))
    # a fine-tune with a vanishing learning rate ends where it started; its worlds take the crowds in turn
    tuned = tmp_path / "tuned"
    assert main(base + ["--out", str(tuned), "--init", str(first / "model.pt"), "--crowds", "default+orca",
                        "--lr", "1e-12", "--seed", "7"]) == 0
    end = load(str(tuned / "model.pt"))
    for a, b in zip(start.state_dict().values(), end.state_dict().values()):
        torch.testing.assert_close(a, b, atol=1e-6, rtol=0)
    meta = json.load(open(tuned / "model.json"))
    assert meta["config"]["crowds"] == "default+orca" and meta["config"]["init"] == str(first / "model.pt")
    # every stage of a mix meets every crowd: world k takes stage k % 2 and crowd k // 2
    from rl2.learn.train import TrainConfig, Trainer
    t = Trainer(TrainConfig(stages="trivial+open_arena", crowds="default+orca", worlds=4, progress=False,
                            out=str(tmp_path / "mix"), total_steps=1))
    assert [(e.stage.name, e.stage.crowd) for e in t.envs] == [
        ("trivial", "default"), ("open_arena", "default"), ("trivial", "orca"), ("open_arena", "orca")]
    with pytest.raises(ValueError, match="unknown crowd"):
        main(base + ["--out", str(tmp_path / "bad"), "--crowds", "default+nobody"])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        main(base + ["--out", str(tmp_path / "bad2"), "--init", str(tmp_path / "missing.pt")])
