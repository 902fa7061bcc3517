"""GAE against hand-computed numbers; network shapes, bounds and checkpoint safety."""

import math

import numpy as np
import pytest
import torch

from rl2.learn.policy import ActorCritic, PolicyConfig, goal_in_robot_frame, load, preprocess_scans, save
from rl2.learn.ppo import compute_gae


def test_gae_hand_computed():
    # One agent, 3 steps, episode ends at t=1 (so t=2 starts a new one).
    r = np.array([[1.0], [2.0], [3.0]])
    v = np.array([[0.5], [1.0], [1.5]])
    d = np.array([[0.0], [1.0], [0.0]])
    last = np.array([2.0])
    g, l = 0.9, 0.8
    # t=2: delta = 3 + 0.9*2 - 1.5 = 3.3; A2 = 3.3
    # t=1: terminal: delta = 2 - 1 = 1; A1 = 1
    # t=0: delta = 1 + 0.9*1.0 - 0.5 = 1.4; A0 = 1.4 + 0.9*0.8*1 = 2.12
    adv, ret = compute_gae(r, v, d, last, g, l)
    np.testing.assert_allclose(adv[:, 0], [2.12, 1.0, 3.3])
    np.testing.assert_allclose(ret, adv + v)


def test_gae_lambda_one_is_discounted_return():
    rng = np.random.default_rng(0)
    r = rng.normal(size=(6, 2))
    v = rng.normal(size=(6, 2))
    d = np.zeros((6, 2))
    last = np.zeros(2)
    _, ret = compute_gae(r, v, d, last, gamma=0.9, lam=1.0)
    want = np.array([sum(0.9 ** k * r[t + k] for k in range(6 - t)) for t in range(6)])
    np.testing.assert_allclose(ret, want)


def test_shapes_and_action_bounds():
    cfg = PolicyConfig()
    m = ActorCritic(cfg)
    scans = torch.rand(7, 3, 360)
    goal = torch.randn(7, 2) * 5
    vel = torch.rand(7, 2)
    a, logp, raw, v = m.act(scans, goal, vel)
    assert a.shape == (7, 2) and logp.shape == (7,) and raw.shape == (7, 2) and v.shape == (7,)
    assert torch.all(a[:, 0] >= 0) and torch.all(a[:, 0] <= cfg.v_max)
    assert torch.all(a[:, 1].abs() <= cfg.w_max)
    mean = m.mean(scans, goal, vel)
    assert torch.all((mean[:, 0] > 0) & (mean[:, 0] < cfg.v_max)) and torch.all(mean[:, 1].abs() < cfg.w_max)
    # Critic over candidate goals equals the per-goal critic.
    goals = torch.randn(50, 2) * 4
    many = m.critic_goals(scans[:1], vel[:1], goals)
    single = m.value(scans[:1].expand(50, -1, -1), goals, vel[:1].expand(50, -1))
    torch.testing.assert_close(many, single, rtol=1e-5, atol=1e-5)


def test_preprocessing():
    s = preprocess_scans(np.array([1.5, np.inf, -np.inf, np.nan, 9.0]), 6.0)
    np.testing.assert_allclose(s, [0.25, 1.0, 0.0, 1.0, 1.0])
    g = goal_in_robot_frame(np.array([[1.0, 1.0, math.pi / 2]]), np.array([[1.0, 3.0]]))
    np.testing.assert_allclose(g, [[2.0, 0.0]], atol=1e-12)


def test_checkpoint_roundtrip_and_bad_files(tmp_path):
    m = ActorCritic()
    p = tmp_path / "m.pt"
    save(m, str(p), {"seed": 1})
    m2 = load(str(p))
    for a, b in zip(m.state_dict().values(), m2.state_dict().values()):
        torch.testing.assert_close(a, b)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load(str(tmp_path / "nope.pt"))
    (tmp_path / "bad.pt").write_bytes(b"garbage")
    with pytest.raises(ValueError, match="bad.pt"):
        load(str(tmp_path / "bad.pt"))
    torch.save({"something": torch.zeros(1)}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not an rl2 policy"):
        load(str(tmp_path / "other.pt"))
