"""The rollout half of the actor-critic on the C++ core (rl2.learn.rollout_policy) against the
torch model it snapshots, and the threaded rollout collection."""

import numpy as np
import pytest
import torch

from rl2.learn.policy import ActorCritic, PolicyConfig
from rl2.learn.rollout_policy import RolloutPolicy


def _batch(n, rng, cfg=PolicyConfig()):
    scans = rng.uniform(0.0, 1.0, (n, cfg.frames, cfg.beams)).astype(np.float32)
    goal = rng.normal(0.0, 5.0, (n, 2)).astype(np.float32)  # beyond the goal clip at times
    vel = np.c_[rng.uniform(0, 1, n), rng.uniform(-1, 1, n)].astype(np.float32)
    return scans, goal, vel


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(4)
    m = ActorCritic(PolicyConfig(v_max=0.9, w_max=1.3, init_log_std=-0.7)).eval()
    with torch.no_grad():
        m.log_std.copy_(torch.tensor([-0.4, -1.1]))
    return m


def test_means_values_and_log_probs_are_the_torch_models(model):
    rng = np.random.default_rng(0)
    scans, goal, vel = _batch(37, rng, model.cfg)
    pol = RolloutPolicy(model)
    act, logp, raw, val = pol.act(scans, goal, vel, rng)
    t = [torch.from_numpy(x) for x in (scans, goal, vel)]
    with torch.no_grad():
        mean, value = model.mean(*t).numpy(), model.value(*t).numpy()
        det, _, raw_det, _ = pol.act(scans, goal, vel, rng, deterministic=True)
        np.testing.assert_allclose(raw_det, mean, atol=2e-5)
        np.testing.assert_allclose(val, value, atol=1e-4, rtol=1e-4)
        # the log-probability of the very samples, as PPO's update will compute it
        torch_logp, _, torch_val = model.evaluate(*t, torch.from_numpy(raw))
    np.testing.assert_allclose(logp, torch_logp.numpy(), atol=2e-4)
    np.testing.assert_allclose(val, torch_val.numpy(), atol=1e-4, rtol=1e-4)
    assert act.dtype == np.float64 and logp.dtype == np.float32 and raw.dtype == np.float32
    # actions are the samples clipped to the limits, as ActorCritic.act clips them
    assert np.all(act[:, 0] >= 0) and np.all(act[:, 0] <= 0.9) and np.all(np.abs(act[:, 1]) <= 1.3)
    np.testing.assert_allclose(act, np.clip(raw, [0.0, -1.3], [0.9, 1.3]), atol=1e-7)
    assert np.any(raw[:, 0] < 0) or np.any(raw[:, 0] > 0.9)  # some samples were clipped: the test saw it


def test_samples_follow_the_models_normal(model):
    rng = np.random.default_rng(1)
    scans, goal, vel = _batch(1, rng, model.cfg)
    pol = RolloutPolicy(model)
    z = []
    for _ in range(3000):
        _, _, raw, _ = pol.act(scans, goal, vel, rng)
        z.append(raw[0])
    z = np.array(z)
    mean = pol.act(scans, goal, vel, rng, deterministic=True)[2][0]
    std = np.exp(model.log_std.detach().numpy())
    np.testing.assert_allclose(z.mean(axis=0), mean, atol=4 * std.max() / np.sqrt(3000))
    np.testing.assert_allclose(z.std(axis=0), std, rtol=0.06)


def test_sync_takes_new_weights_and_bad_batches_are_refused(model):
    rng = np.random.default_rng(2)
    scans, goal, vel = _batch(4, rng, model.cfg)
    m = ActorCritic(model.cfg)
    m.load_state_dict(model.state_dict())
    pol = RolloutPolicy(m)
    before = pol.value(scans, goal, vel)
    with torch.no_grad():
        m.critic.head.bias.add_(1.0)
    np.testing.assert_array_equal(pol.value(scans, goal, vel), before)  # a snapshot
    pol.sync(m)
    np.testing.assert_allclose(pol.value(scans, goal, vel), before + 1.0, atol=1e-5)
    with pytest.raises(ValueError, match="goals must be an \\[N, 2\\]"):
        pol.value(scans, goal[:3], vel)
    with pytest.raises(ValueError, match="scans must be an \\[N, 3, 360\\]"):
        pol.value(scans[:, :2], goal, vel)
    bad = goal.copy()
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="finite"):
        pol.value(scans, bad, vel)
    assert pol.value(scans[:0], goal[:0], vel[:0]).shape == (0,)


def test_threaded_rollout_is_the_single_threaded_one(tmp_path):
    """Each world samples from its own generator, so the rollout does not depend on how
    the worlds are spread over threads."""
    from rl2.learn.train import Trainer, TrainConfig
    batches = []
    for threads in (1, 2):
        cfg = TrainConfig(stages="trivial", worlds=3, horizon=24, rollout_threads=threads, seed=9,
                          out=str(tmp_path / f"t{threads}"), progress=False)
        tr = Trainer(cfg)
        batches.append(tr.collect())
        batches.append(tr.collect())  # a second rollout continues the worlds
    for (a, oa, na), (b, ob, nb) in ((batches[0], batches[2]), (batches[1], batches[3])):
        assert na == nb == 24 * 3 * 16
        for k in a:
            torch.testing.assert_close(a[k], b[k], rtol=0, atol=0)
        assert oa == ob
    assert len(batches[0][1]) + len(batches[1][1]) > 0  # episodes ended: resets were exercised


def test_train_config_refuses_bad_fields():
    from rl2.learn.train import TrainConfig
    with pytest.raises(ValueError, match="rollout_threads must be >= 1"):
        TrainConfig(rollout_threads=0)
    with pytest.raises(ValueError, match="gamma must be in"):
        TrainConfig(gamma=1.5)
