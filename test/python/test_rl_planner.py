"""The RL planner at run time: scan history and resampling, action bounds, critic
scoring of candidate goals, errors on bad input, and the in-process navigator plug-in."""

import math

import numpy as np
import pytest
import torch

from rl2 import _core
from rl2.learn.policy import ActorCritic, PolicyConfig
from rl2.learn.rl_policy import DEFAULT_MODEL, RlPolicy
from rl2.nav.navigator import ExternalLocalPlanner, Observation
from rl2.nav.observation import preprocess_scans
from rl2.nav.rl_planner import RlLocalPlanner


@pytest.fixture
def policy():
    torch.manual_seed(0)
    return RlPolicy(ActorCritic(PolicyConfig()))


def test_history_keeps_the_last_frames(policy):
    scans = [np.full(360, r, dtype=np.float32) for r in (1.0, 2.0, 3.0, 4.0)]
    policy.push_scan(scans[0])
    assert np.allclose(policy.frames, 1.0 / 6.0)  # the first scan fills every frame
    for s in scans[1:]:
        policy.push_scan(s)
    assert np.allclose(policy.frames[:, 0], [2 / 6, 3 / 6, 4 / 6])


def test_other_scan_layouts_are_resampled_by_angle(policy):
    ref = np.linspace(0.5, 5.5, 360).astype(np.float32)
    policy.push_scan(ref)
    expect = policy.frames[-1].copy()
    # 720 beams at half the increment, same start: every other beam is the reference's
    fine = np.repeat(ref, 2)
    policy.reset()
    policy.push_scan(fine, -math.pi, math.pi / 360)
    assert np.allclose(policy.frames[-1], expect)
    # the same scan starting at 0 rad instead of -pi (rolled by half a turn)
    policy.reset()
    policy.push_scan(np.roll(ref, -180), 0.0, 2 * math.pi / 360)
    assert np.allclose(policy.frames[-1], expect)
    # a 180-degree scan covering the front only: the back reads as max range
    policy.reset()
    policy.push_scan(ref[90:270], -math.pi / 2, 2 * math.pi / 360)
    assert np.allclose(policy.frames[-1][90:270], expect[90:270])
    assert np.allclose(policy.frames[-1][:90], 1.0) and np.allclose(policy.frames[-1][270:], 1.0)


def test_actions_within_limits_and_deterministic(policy):
    rng = np.random.default_rng(1)
    for _ in range(20):
        policy.push_scan(rng.uniform(0.2, 8.0, 360))
        g = rng.uniform(-5, 5, 2)
        v, w = policy.act(g, (0.3, 0.1))
        assert 0.0 <= v <= 1.0 and -1.0 <= w <= 1.0
        assert (v, w) == policy.act(g, (0.3, 0.1))  # mean action: repeatable


@pytest.mark.parametrize("trained", [False, True])
def test_deterministic_act_is_the_torch_models_mean_action(policy, trained):
    # RlPolicy.act runs the C++ core's network: it must give torch's deterministic action
    # (float32 rounding apart), for random and for the committed weights, goals beyond the clip included
    # (the final-approach rule, which changes commands for goals within 1.5 m, is off here)
    policy = RlPolicy.from_file(DEFAULT_MODEL, final_approach=False) if trained else \
        RlPolicy(policy.model, final_approach=False)
    rng = np.random.default_rng(3)
    for _ in range(50):
        policy.push_scan(rng.uniform(0.1, 8.0, 360).astype(np.float32))
        goal, vel = rng.normal(0, 8, 2), (rng.uniform(0, 1), rng.uniform(-1, 1))
        v, w = policy.act(goal, vel)
        scans, vt = policy._inputs(vel)
        with torch.no_grad():
            a, _, _, _ = policy.model.act(scans, torch.tensor(goal[None], dtype=torch.float32), vt, deterministic=True)
        assert v == pytest.approx(float(a[0, 0]), abs=2e-6) and w == pytest.approx(float(a[0, 1]), abs=2e-6)


def test_inference_network_rejects_weights_that_do_not_fit(policy):
    s = _core.PolicyNetworkSettings()
    w = {k: v.numpy() for k, v in policy.model.state_dict().items()}
    _core.PolicyNetwork(s, w)  # the full state dict (log_std, limits included) is fine
    with pytest.raises(ValueError, match="'critic.fc1.weight' is missing"):
        _core.PolicyNetwork(s, {k: v for k, v in w.items() if k != "critic.fc1.weight"})
    with pytest.raises(ValueError, match=r"'actor.conv1.weight' has shape \[32, 4, 5\]"):
        _core.PolicyNetwork(s, {**w, "actor.conv1.weight": np.zeros((32, 4, 5), np.float32)})
    bad = w["actor.head.bias"].copy()
    bad[0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        _core.PolicyNetwork(s, {**w, "actor.head.bias": bad})
    s.frames = 4  # a network for 4 frames needs 4-channel convolutions
    with pytest.raises(ValueError, match=r"needs \[32, 4, 5\]"):
        _core.PolicyNetwork(s, w)
    net = _core.PolicyNetwork(_core.PolicyNetworkSettings(), w)  # the defaults are PolicyConfig's
    with pytest.raises(ValueError, match=r"\[3, 360\]"):
        net.actor_mean(np.zeros((3, 359), np.float32), (1.0, 0.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="finite"):
        net.actor_mean(np.full((3, 360), np.nan, np.float32), (1.0, 0.0), (0.0, 0.0))


def test_score_goals_matches_the_value_of_each_goal(policy):
    rng = np.random.default_rng(2)
    policy.push_scan(rng.uniform(0.2, 8.0, 360))
    goals = rng.uniform(-4, 4, size=(7, 2))
    vals = policy.score_goals(goals, (0.5, 0.0))
    assert vals.shape == (7,)
    scans = torch.from_numpy(np.repeat(policy.frames[None], 7, axis=0))
    with torch.no_grad():
        direct = policy.model.value(scans, torch.from_numpy(goals.astype(np.float32)),
                                    torch.tensor([[0.5, 0.0]]).expand(7, 2)).numpy()
    assert np.allclose(vals, direct, atol=1e-5)
    assert policy.score_goals(np.zeros((0, 2)), (0.0, 0.0)).shape == (0,)


def test_bad_inputs_raise_clear_errors(policy):
    with pytest.raises(RuntimeError, match="no scan"):
        policy.act((1.0, 0.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="bad scan"):
        policy.push_scan(np.zeros(0))
    with pytest.raises(ValueError, match="bad scan"):
        policy.push_scan(np.ones(360), float("nan"), 0.01)
    r = np.full(360, 2.0)
    r[:100] = np.nan  # some REP 117 invalid readings: read as max range, no error
    policy.push_scan(r)
    assert np.allclose(policy.frames[-1, :100], 1.0) and policy.frames[-1, 200] < 1.0
    policy.push_scan(np.full(360, np.inf))  # nothing in range: fine
    with pytest.raises(ValueError, match="NaN"):  # a broken lidar must not read as free space
        policy.push_scan(np.full(360, np.nan))
    with pytest.raises(ValueError, match="goal"):
        policy.act((float("nan"), 0.0), (0.0, 0.0))
    with pytest.raises(ValueError, match="velocity"):
        policy.act((1.0, 0.0), (float("inf"), 0.0))
    with pytest.raises(ValueError, match="finite"):
        policy.score_goals(np.array([[np.inf, 0.0]]), (0.0, 0.0))


def test_local_planner_plugin_uses_the_robot_frame(policy):
    lp = RlLocalPlanner(policy)
    scan = np.full(360, 5.0, dtype=np.float32)
    # robot at (2, 1) facing +y; a sub-goal 2 m ahead is (0, 2)... in the robot frame (2, 0)
    obs = Observation(pose=(2.0, 1.0, math.pi / 2), velocity=(0.0, 0.0), scan=scan)
    v, w, err = lp.compute(obs, (2.0, 3.0), None)
    assert err == ""
    assert (v, w) == policy.act((2.0, 0.0), (0.0, 0.0))
    ext = ExternalLocalPlanner()
    assert ext.compute(obs, (2.0, 3.0), None) == (0.0, 0.0, "") and ext.external


def test_safetensors_export_round_trip_and_bad_files(policy, tmp_path):
    from rl2.learn.policy import export_safetensors
    path = str(tmp_path / "p.safetensors")
    export_safetensors(policy.model, path)
    other = RlPolicy.from_file(path)
    rng = np.random.default_rng(5)
    for _ in range(10):
        r = rng.uniform(0.2, 7.0, 360)
        policy.push_scan(r)
        other.push_scan(r)
        g, v = rng.normal(0, 3, 2), (0.4, -0.2)
        assert policy.act(g, v) == other.act(g, v)
    with pytest.raises(ValueError, match="stochastic actions need the torch checkpoint"):
        RlPolicy.from_file(path, deterministic=False)
    blob = open(path, "rb").read()
    for name, data, why in [("missing.safetensors", None, "cannot be opened"),
                            ("short.safetensors", blob[:5], "shorter than"),
                            ("cut.safetensors", blob[: len(blob) // 2], "do not fit"),
                            ("json.safetensors", blob[:8] + b"x" + blob[9:], "bad JSON header"),
                            ("huge.safetensors", b"\xff" * 8 + blob[8:], "exceeds the file")]:
        p = str(tmp_path / name)
        if data is not None:
            open(p, "wb").write(data)
        with pytest.raises(ValueError, match=why) as e:
            RlPolicy.from_file(p)
        assert name in str(e.value)  # the error names the file
    _, meta = _core.read_safetensors(path)
    assert meta["beams"] == "360" and float(meta["goal_scale"]) == policy.cfg.goal_scale


def test_training_and_run_time_scan_normalization_agree(policy):
    # training normalizes batches (rl2.nav.observation.preprocess_scans -> _core.normalize_scans),
    # the run-time planner one scan at a time; both against a numpy reference
    rng = np.random.default_rng(9)
    r = rng.uniform(-1, 9, (4, 3, 360)).astype(np.float32)
    r[..., ::7], r[..., ::11], r[..., ::13] = np.nan, np.inf, -np.inf
    m = policy.cfg.max_range
    ref = np.where(np.isnan(r) | (r > m), m, r)
    ref = np.where(ref < 0, 0.0, ref).astype(np.float32) / np.float32(m)
    batch = preprocess_scans(r, m)
    assert batch.shape == r.shape and batch.dtype == np.float32
    assert np.array_equal(batch, ref)
    policy.push_scan(r[2, 1])
    assert np.array_equal(policy.frames[-1], ref[2, 1])
    with pytest.raises(ValueError, match="max_range"):
        preprocess_scans(r, 0.0)


def test_frame_stride_training_and_run_time_stack_the_same_scans(tmp_path):
    """With frame_stride 3 the network sees scans t-6, t-3, t: the training env and the
    run-time planner (also after a safetensors round trip) stack the same ones."""
    from rl2.learn.crowd_env import CrowdNavEnv, StageConfig
    from rl2.learn.policy import export_safetensors
    torch.manual_seed(0)
    cfg = PolicyConfig(frame_stride=3)
    pol = RlPolicy(ActorCritic(cfg))
    path = str(tmp_path / "s3.safetensors")
    export_safetensors(pol.model, path)
    exported = RlPolicy.from_file(path)
    assert exported.planner.settings.frame_stride == 3 and exported.cfg.frame_stride == 3
    env = CrowdNavEnv(StageConfig(robots=1, pedestrians=10, goal_distance=(3.0, 6.0), max_steps=100), seed=2, policy=cfg)
    obs = env.reset()
    raw = [env.world.scans[0].copy()]
    for p in (pol, exported):
        p.push_scan(raw[0])
    for k in range(8):
        obs, _, done, _ = env.step(np.array([[0.5, 0.3]]))
        assert not done[0]
        raw.append(env.world.scans[0].copy())
        for p in (pol, exported):
            p.push_scan(raw[-1])
        expect = preprocess_scans(np.stack([raw[max(0, len(raw) - 1 - j)] for j in (6, 3, 0)]), 6.0)
        assert np.allclose(obs["scans"][0], expect)
        assert np.allclose(pol.frames, expect) and np.allclose(exported.frames, expect)
    from rl2.learn.rollout_policy import network_weights
    s = _core.RlPlannerSettings()
    s.frame_stride = 0
    with pytest.raises(ValueError, match="frame_stride must be >= 1"):
        _core.RlPlanner(s, network_weights(pol.model))


def test_policy_config_checks_its_fields_and_counts_the_history():
    from rl2.nav.observation import PolicyConfig
    assert PolicyConfig().history == 3 and PolicyConfig(frame_stride=3).history == 7
    assert PolicyConfig(frames=4, frame_stride=2).history == 7
    for bad in ({"frame_stride": 0}, {"frames": 0}, {"v_max": 0.0}, {"max_range": -1.0}):
        with pytest.raises(ValueError, match=f"PolicyConfig.{next(iter(bad))} must be"):
            PolicyConfig(**bad)


def test_the_committed_model_stacks_consecutive_scans():
    assert RlPolicy.from_file(DEFAULT_MODEL).cfg.frame_stride == 1
    assert _core.RlPlanner.from_file(DEFAULT_MODEL.replace(".pt", ".safetensors")).settings.frame_stride == 1


def test_static_guard_holds_the_actor_short_of_a_mapped_wall(policy):
    from rl2.nav.navigator import Navigator
    data = np.zeros((80, 160), np.int8)
    data[:, 100:] = 100  # a wall from x = 5 m
    grid = _core.OccupancyGrid(data, 0.05, (0.0, 0.0, 0.0))
    scan = np.full(360, 5.0, dtype=np.float32)
    plain = RlLocalPlanner(RlPolicy(policy.model), static_guard=False)
    guarded = RlLocalPlanner(RlPolicy(policy.model))
    Navigator(grid, None, plain)
    Navigator(grid, None, guarded)  # the navigator hands its map over
    assert plain.guard is None and guarded.guard is not None
    far = Observation(pose=(2.0, 2.0, 0.0), velocity=(0.5, 0.0), scan=scan)
    assert guarded.compute(far, (4.0, 2.0), None) == plain.compute(far, (4.0, 2.0), None)
    assert guarded.guard_scale == 1.0
    # 0.24 m before the wall at 0.5 m/s: braking alone needs 0.125 m; no forward speed is safe
    near = Observation(pose=(4.76, 2.0, 0.0), velocity=(0.5, 0.0), scan=scan)
    v, w, _ = guarded.compute(near, (6.0, 2.0), None)
    vp, wp, _ = plain.compute(near, (6.0, 2.0), None)
    assert vp > 0 and v == 0.0 and w == wp and guarded.guard_scale == 0.0
    g = _core.StaticGuard(grid)
    with pytest.raises(ValueError, match="finite"):
        g.filter((float("nan"), 2.0, 0.0), 0.0, 0.5, 0.0)
    with pytest.raises(ValueError, match="pose"):
        g.filter((2.0, 2.0), 0.0, 0.5, 0.0)
    bad = _core.StaticGuardSettings()
    bad.margin = -1.0
    with pytest.raises(ValueError, match="margin"):
        _core.StaticGuard(grid, bad)
