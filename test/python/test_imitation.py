"""rl2.learn.imitation: DAgger from the privileged oracle (collector, fit, a tiny run)."""

import json
import os

import numpy as np
import pytest
import torch

from rl2.learn.imitation import Collector, ImitationConfig, fit, mse, run
from rl2.learn.oracle_planner import OraclePlanner
from rl2.learn.policy import ActorCritic, load
from rl2.learn.rl_policy import DEFAULT_MODEL, RlPolicy
from rl2.sim.episode import Task, run_episode


class Recorder(OraclePlanner):
    """The oracle, remembering the commands it returned."""

    def __init__(self):
        super().__init__()
        self.returned = []

    def compute(self, obs, subgoal, costmap):
        v, w, why = super().compute(obs, subgoal, costmap)
        self.returned.append((v, w))
        return v, w, why


def collect(beta):
    student = RlPolicy(load(DEFAULT_MODEL))
    teacher = Recorder()
    col = Collector(student, teacher, beta, np.random.default_rng(0))
    traj = []
    r = run_episode(Task("open_crossing", 20, 3.0), 123, "dagger", lambda: col, trajectory=traj)
    return col, teacher, r, traj


def test_collector_labels_every_cycle_with_the_oracles_command():
    col, teacher, r, traj = collect(beta=0.0)
    data = col.arrays()
    n = len(data["label"])
    assert n == len(traj) and n >= 25             # one sample per 10 Hz control cycle
    np.testing.assert_allclose(data["label"], np.asarray(teacher.returned, dtype=np.float32))
    assert data["scans"].shape == (n, 3, 360) and data["goal"].shape == (n, 2) and data["vel"].shape == (n, 2)
    assert 0.0 <= data["scans"].min() and data["scans"].max() <= 1.0


def test_beta_picks_who_drives():
    # beta 0: the episode is the student's (same path as the plain RL planner); beta 1: the oracle's
    from rl2.nav.rl_planner import RlLocalPlanner
    _, _, _, traj0 = collect(beta=0.0)
    plain = []
    run_episode(Task("open_crossing", 20, 3.0), 123, "rl", lambda: RlLocalPlanner(RlPolicy(load(DEFAULT_MODEL))),
                trajectory=plain)
    np.testing.assert_allclose(np.asarray(traj0)[:, 1:3], np.asarray(plain)[:, 1:3])
    _, _, _, traj1 = collect(beta=1.0)
    oracle = []
    run_episode(Task("open_crossing", 20, 3.0), 123, "oracle", OraclePlanner, trajectory=oracle)
    np.testing.assert_allclose(np.asarray(traj1)[:, 1:3], np.asarray(oracle)[:, 1:3])
    assert not np.allclose(np.asarray(traj0)[:, 1:3], np.asarray(traj1)[:, 1:3])


def test_fit_moves_the_actor_to_the_labels_and_leaves_the_critic():
    torch.manual_seed(0)
    model = ActorCritic()
    rng = np.random.default_rng(0)
    n = 512
    data = {"scans": rng.uniform(0, 1, (n, 3, 360)).astype(np.float16),
            "goal": rng.uniform(-3, 3, (n, 2)).astype(np.float32),
            "vel": rng.uniform(0, 1, (n, 2)).astype(np.float32)}
    # a learnable target: turn toward the goal's side, drive faster when it is ahead
    data["label"] = np.stack([0.5 + 0.4 * np.tanh(data["goal"][:, 0]), 0.8 * np.tanh(data["goal"][:, 1])],
                             axis=1).astype(np.float32)
    critic = {k: v.clone() for k, v in model.critic.state_dict().items()}
    log_std = model.log_std.detach().clone()
    before = mse(model, data)
    opt = torch.optim.Adam(model.actor.parameters(), lr=1e-3)
    fit(model, data, 20, 64, opt, torch.Generator().manual_seed(0))
    after = mse(model, data)
    assert after < 0.3 * before
    for k, v in model.critic.state_dict().items():
        assert torch.equal(v, critic[k])
    assert torch.equal(model.log_std.detach(), log_std)


def test_fit_samples_bounds_each_pass():
    model = ActorCritic()
    n = 300
    data = {"scans": np.zeros((n, 3, 360), np.float16), "goal": np.zeros((n, 2), np.float32),
            "vel": np.zeros((n, 2), np.float32), "label": np.full((n, 2), 0.5, np.float32)}
    steps = []
    opt = torch.optim.Adam(model.actor.parameters(), lr=1e-3)
    opt.step = (lambda step: lambda *a, **k: (steps.append(1), step(*a, **k))[1])(opt.step)
    fit(model, data, 2, 64, opt, torch.Generator().manual_seed(0), samples=100)
    assert len(steps) == 2 * 2          # 100 samples in minibatches of 64: 2 steps per pass
    steps.clear()
    fit(model, data, 1, 64, opt, torch.Generator().manual_seed(0))
    assert len(steps) == 5              # a full epoch: ceil(300 / 64)


def test_a_tiny_run_writes_a_loadable_model_and_its_record(tmp_path):
    out = str(tmp_path / "dagger")
    cfg = ImitationConfig(init=DEFAULT_MODEL, out=out, iterations=2, episodes=2, tasks="open_crossing+supermarket",
                          max_time=2.0, workers=1, threads=1)
    record = run(cfg, "python -m rl2.learn.imitation (test)", log=lambda *_: None)
    model = load(os.path.join(out, "model.pt"))   # weights_only
    init = load(DEFAULT_MODEL)
    for k, v in init.critic.state_dict().items():
        assert torch.equal(model.critic.state_dict()[k], v)
    assert any(not torch.equal(model.actor.state_dict()[k], v) for k, v in init.actor.state_dict().items())
    with open(os.path.join(out, "model.json")) as f:
        saved = json.load(f)
    assert saved == json.loads(json.dumps(record))
    assert saved["imitation"]["iterations"] == 2 and saved["imitation"]["episodes"] == 4
    assert saved["commands"][-1]["command"] == "python -m rl2.learn.imitation (test)"
    assert "evaluation" not in saved  # the starting model's evaluation does not describe this one
    rows = open(os.path.join(out, "imitation.csv")).read().splitlines()
    assert len(rows) == 3 and rows[0].startswith("iteration,beta")
    assert not os.path.exists(os.path.join(out, "student.pt"))


@pytest.mark.parametrize("kw, match", [({"tasks": "corridor+mall"}, "unknown task 'mall'"),
                                       ({"beta": 1.5}, "beta"), ({"episodes": 0}, "episodes"),
                                       ({"seed": 25}, "seed"), ({"fit_samples": -1}, "fit_samples"),
                                       ({"pedestrians": "100+x"}, "pedestrians"), ({"pedestrians": "0"}, "pedestrians"),
                                       ({"teacher": "human"}, "unknown teacher 'human'"),
                                       ({"crowds": "default+boids"}, "unknown crowd 'boids'"), ({"crowds": ""}, "crowds")])
def test_bad_configs_are_refused(kw, match):
    with pytest.raises(ValueError, match=match):
        ImitationConfig(**kw).validate()


def test_crowd_variants_cycle_over_the_episodes(tmp_path):
    out = str(tmp_path / "dagger")
    cfg = ImitationConfig(init=DEFAULT_MODEL, out=out, iterations=1, episodes=4, tasks="supermarket",
                          pedestrians="20", crowds="default+orca", max_time=2.0, workers=1, threads=1)
    lines = []
    run(cfg, "test", log=lines.append)
    assert "'supermarket'" in lines[0] and "'supermarket/orca'" in lines[0]  # both crowds' episodes ran


def test_the_world_model_teacher_labels_episodes():
    from rl2.learn.imitation import _episode, _init_worker
    _init_worker(DEFAULT_MODEL)
    name, outcome, arrays = _episode(("open_crossing", 50, 3.0, 123, DEFAULT_MODEL, 1.0, False, "oracle-world", "default"))
    assert name == "open_crossing" and len(arrays["label"]) == 30  # 3 s at 10 Hz
    assert (arrays["label"][:, 0] >= 0).all() and (arrays["label"][:, 0] <= 1.0 + 1e-6).all()
