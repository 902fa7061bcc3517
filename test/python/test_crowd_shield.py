"""rl2.nav.crowd_shield and the core pieces under it (PeopleTracker, CrowdPredictor): people
from scans, their predicted reaction, and the actor's command replaced only when it would
touch someone."""

import math

import numpy as np
import pytest

from rl2 import _core
from rl2.nav.crowd_shield import CrowdShield, CrowdShieldSettings
from rl2.nav.navigator import Observation


def room():
    data = np.zeros((200, 200), dtype=np.int8)  # 10 m x 10 m, walls on the border, origin (0, 0)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return _core.OccupancyGrid(data, 0.05)


def scan(grid, pose, people):
    """A noise-free 360-beam scan (REP 117: +inf = nothing in range) of the room and people [P, 5]."""
    rc = _core.RayCaster(grid, 6.0)
    circles = np.array([[p[0], p[1], p[4]] for p in people], dtype=float).reshape(-1, 3)
    return rc.cast_scans(np.array([pose], dtype=float), 360, -math.pi, 2 * math.pi / 360, circles)[0]


def obs(t, pose, v, grid, people):
    return Observation(pose=tuple(pose), velocity=(v, 0.0), scan=scan(grid, pose, people), angle_min=-math.pi,
                       angle_increment=2 * math.pi / 360, time=t)


def walk(people, t):
    p = np.array(people, dtype=float)
    p[:, :2] += p[:, 2:4] * t
    return p


def test_tracker_follows_people_in_a_world():
    # the corridor scene: tracked people near the robot against the World's own
    from rl2.eval.evaluation import EVAL_SEED_BASE
    from rl2.sim.episode import Task, _scenario_episode
    grid, flows, start, _, settings = _scenario_episode(Task("corridor", 100, 240.0), EVAL_SEED_BASE)
    world = _core.World(grid, settings, flows, 100, np.array([start], dtype=float), 3)
    lid = settings.lidar
    tr = _core.PeopleTracker(grid)
    err, verr, seen, near = [], [], 0, 0
    for k in range(60):
        world.step(np.zeros((1, 2)))
        pose = world.true_poses[0]
        tr.update(world.time, pose, world.scans[0], -lid.fov / 2, lid.fov / lid.beams, lid.range_min, lid.range_max)
        if k < 5:
            continue
        peds = np.asarray(world.pedestrians).reshape(-1, 7)
        ppl = tr.people(world.time)
        for p in peds[np.hypot(peds[:, 0] - pose[0], peds[:, 1] - pose[1]) < 3.0]:
            near += 1
            d = np.hypot(ppl[:, 0] - p[0], ppl[:, 1] - p[1]) if len(ppl) else np.array([np.inf])
            j = int(d.argmin())
            if d[j] < 0.5:
                seen += 1
                err.append(d[j])
                verr.append(math.hypot(ppl[j, 2] - p[2], ppl[j, 3] - p[3]))
    assert near > 100
    assert seen / near > 0.75                 # the rest are hidden behind others
    assert np.median(err) < 0.15 and np.median(verr) < 0.3   # measured: 0.10 m, 0.2 m/s
    assert tr.tracks.shape[1] == 7 and tr.detections.shape[1] == 2


def test_predictor_checks_its_inputs():
    pred = _core.CrowdPredictor(room(), _core.WorldSettings())
    cmds = np.zeros((2, 5, 2))
    clear, poses = pred.predict(np.array([5.0, 5.0, 0.0]), 0.0, 0.0, np.zeros((0, 5)), cmds)
    assert clear.shape == (2, 5) and poses.shape == (2, 5, 3)
    np.testing.assert_allclose(clear, 5.0 - 0.05 - 0.025 - 0.18, atol=0.03)  # the walls only
    # an intended velocity (ivx, ivy): a standing person who wants to cross the robot's path
    still = np.array([[7.0, 6.0, 0.0, 0.0, 0.25]])
    crossing = np.array([[7.0, 6.0, 0.0, 0.0, 0.25, 0.0, -1.2]])
    ahead = np.repeat(np.array([[[0.8, 0.0]]]), 20, axis=1)
    c_still, _ = pred.predict(np.array([5.0, 5.0, 0.0]), 0.8, 0.0, still, ahead)
    c_cross, _ = pred.predict(np.array([5.0, 5.0, 0.0]), 0.8, 0.0, crossing, ahead)
    assert c_cross.min() < c_still.min() - 0.1   # measured: 0.61 vs 0.81 m
    with pytest.raises(ValueError, match=r"\[P, 5\]"):
        pred.predict(np.array([5.0, 5.0, 0.0]), 0.0, 0.0, np.zeros((1, 4)), cmds)
    with pytest.raises(ValueError, match=r"\[C, K, 2\]"):
        pred.predict(np.array([5.0, 5.0, 0.0]), 0.0, 0.0, np.zeros((0, 5)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        pred.predict(np.array([5.0, 5.0, 0.0]), 0.0, 0.0, np.array([[1.0, np.nan, 0, 0, 0.25]]), cmds)


def test_shield_replaces_a_command_into_someone_walking_at_the_robot():
    grid = room()
    shield = CrowdShield(grid, CrowdShieldSettings(horizon=1.0))  # 1 s: out of reach at first sight
    people = [[4.0, 5.0, -1.0, 0.0, 0.25]]     # on the robot's line, walking at it
    notes = []
    for k in range(10):
        t = 0.1 * k
        pose = (2.0 + 0.6 * t, 5.0, 0.0)      # the robot drives at them at 0.6 m/s
        v, w, why = shield.filter(obs(t, pose, 0.6, grid, walk(people, t)), (8.0, 5.0), 0.8, 0.0)
        notes.append(why)
        if why:
            break
    assert notes[0] == ""                       # first sighting: no velocity yet
    assert "predicted gap" in notes[-1] and shield.vetoes == 1
    # the default 2 s horizon reaches them at first sight, standing as they seem to be (1.57 m
    # ahead of a robot speeding up to the 0.8 m/s asked)
    assert CrowdShieldSettings().horizon == 2.0
    long = CrowdShield(grid, CrowdShieldSettings())
    assert "within 2 s" in long.filter(obs(0.0, (2.0, 5.0, 0.0), 0.6, grid, walk(people, 0.0)), (8.0, 5.0), 0.8, 0.0)[2]
    # (the people it predicts give way to the robot, half as much as the simulator's do, and
    # this one does not, so the alarm comes late: every candidate touches them; a safe one is
    # taken when it exists, below)


def test_robot_regard_reaches_the_core_and_moves_the_alarm():
    """How much the predicted people mind the robot: the Python default is the core's, and the
    less they mind it, the sooner the shield vetoes driving at someone walking at it."""
    assert CrowdShieldSettings().robot_regard == _core.CrowdShieldSettings().robot_regard == 0.0
    assert CrowdShieldSettings(robot_regard=0.2).core().robot_regard == 0.2
    grid = room()
    people = [[4.0, 5.0, -1.0, 0.0, 0.25]]
    first = {}
    for regard in (1.0, 0.5, 0.0):
        shield = CrowdShield(grid, CrowdShieldSettings(robot_regard=regard))
        for k in range(20):
            t = 0.1 * k
            pose = (2.0 + 0.6 * t, 5.0, 0.0)
            if shield.filter(obs(t, pose, 0.6, grid, walk(people, t)), (8.0, 5.0), 0.8, 0.0)[2]:
                first[regard] = k
                break
    assert set(first) == {1.0, 0.5, 0.0}
    assert first[0.0] < first[0.5] < first[1.0]


def test_shield_takes_a_safe_candidate_when_there_is_one():
    grid = room()
    shield = CrowdShield(grid, CrowdShieldSettings())
    pose = (9.0, 5.0, 0.0)                      # 0.8 m short of the east wall's face, heading at it
    v, w, why = shield.filter(obs(0.0, pose, 0.6, grid, []), (9.9, 5.0), 0.8, 0.0)
    assert "predicted gap" in why and v < 0.8
    seq = np.repeat(np.array([[[v, w]]]), shield.steps, axis=1)
    clear, _ = shield.predictor.predict(np.array(pose), 0.6, 0.0, np.zeros((0, 5)), seq)
    assert clear.min() > 0.0                    # the replacement stops or turns in time


def test_shield_leaves_a_clear_command_alone():
    grid = room()
    shield = CrowdShield(grid, CrowdShieldSettings())
    pose = (2.0, 5.0, 0.0)
    people = [[5.0, 8.0, 0.0, 0.5, 0.25]]       # off to the side, walking away
    for k in range(10):
        t = 0.1 * k
        v, w, why = shield.filter(obs(t, pose, 0.6, grid, walk(people, t)), (8.0, 5.0), 0.8, 0.1)
        assert (v, w, why) == (0.8, 0.1, "")
    assert shield.vetoes == 0 and shield.cycles == 10


def test_settings_are_checked():
    with pytest.raises(ValueError, match="margin"):
        CrowdShield(room(), CrowdShieldSettings(margin=-0.1))
    with pytest.raises(ValueError, match="horizon"):
        CrowdShield(room(), CrowdShieldSettings(horizon=0.0))
    for regard in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match="robot_regard"):
            CrowdShield(room(), CrowdShieldSettings(robot_regard=regard))
    bad = _core.PeopleTrackerSettings()
    bad.gate = 0.0
    with pytest.raises(ValueError, match="gate"):
        _core.PeopleTracker(room(), bad)


def test_knowledge_is_checked():
    for k in ("tracked+dir", "tracked+intent", "truepos", "truevel+speed", "visible"):  # the World's: needs it
        with pytest.raises(RuntimeError, match="attach_world"):
            CrowdShield(room(), CrowdShieldSettings(knowledge=k)).people(0.0, (5.0, 5.0, 0.0))
    for k in ("lidar", "true+goal", "", "true+", "seen+speed"):
        with pytest.raises(ValueError, match="knowledge"):
            CrowdShield(room(), CrowdShieldSettings(knowledge=k))
    bad = _core.RoutePrior()
    bad.max_angle = 4.0
    with pytest.raises(ValueError, match="max_angle"):
        CrowdShield(room(), CrowdShieldSettings(route_prior=bad))
    shield = CrowdShield(room(), CrowdShieldSettings(knowledge="true"))
    with pytest.raises(RuntimeError, match="attach_world"):
        shield.people(0.0, (5.0, 5.0, 0.0))


class Crowd:
    """The two things the privileged knowledge reads from a World: its people [N, 7] and
    their intents [N, 3] (preferred speed, unit direction)."""

    def __init__(self, people, intents):
        self.pedestrians = np.hstack([np.asarray(people, dtype=float), np.zeros((len(people), 2))])
        self.pedestrian_intents = np.asarray(intents, dtype=float)


def test_visible_knowledge_is_the_people_the_scan_sees():
    grid = room()
    pose = (2.0, 5.0, 0.3)
    people = [[4.0, 5.0, 0.5, 0.0, 0.25],    # in front
              [6.0, 5.0, 0.5, 0.0, 0.25],    # straight behind the first: hidden
              [4.0, 7.0, 0.0, -0.2, 0.25],   # to the left, in view
              [9.0, 5.0, 0.0, 0.0, 0.25]]    # beyond people_radius (7 m)
    for states, rows in (("visible", [0, 2]), ("true", [0, 1, 2])):
        shield = CrowdShield(grid, CrowdShieldSettings(knowledge=f"{states}+speed"))
        shield.attach_world(Crowd(people, [[1.3, 1.0, 0.0]] * 4))
        if states == "visible":
            with pytest.raises(RuntimeError, match="scan"):
                shield.people(0.0, pose)
        shield.filter(obs(0.0, pose, 0.0, grid, people), (5.0, 5.0), 0.0, 0.0)
        p = shield.people(0.0, pose)
        np.testing.assert_allclose(p[:, :5], np.asarray(people)[rows])
        np.testing.assert_allclose(p[:, 5:], [[1.15, 0.0], [1.15, 0.0], [0.0, -1.15]][:len(rows)] if states == "true"
                                   else [[1.15, 0.0], [0.0, -1.15]])   # on along the heading at >= 1.15 m/s


def test_tracker_states_corrected_by_the_truth():
    # people walking across the room, tracked for a second; then the tracker's people with the
    # true position or velocity of the person each is, or with that person's own intent
    grid = room()
    pose = (2.0, 5.0, 0.0)
    start = np.array([[4.0, 4.0, 0.0, 0.6, 0.25], [5.0, 6.5, -0.4, 0.0, 0.25]])
    intents = [[1.4, 0.0, 1.0], [0.9, -1.0, 0.0]]
    shields = {k: CrowdShield(grid, CrowdShieldSettings(knowledge=k))
               for k in ("tracked", "truepos", "truevel+speed", "truestate", "tracked+intent")}
    for k in range(11):
        t = 0.1 * k
        now = walk(start, t)
        for sh in shields.values():
            sh.attach_world(Crowd(now, intents))
            sh.filter(obs(t, pose, 0.0, grid, now), (5.0, 5.0), 0.0, 0.0)
    aligned = shields["tracked"].tracker.aligned_pose
    tracked = shields["tracked"].people(t, aligned)
    assert len(tracked) == 2
    order = np.argsort(tracked[:, 0])                      # the first person is the one at x 4
    tracked = tracked[order]
    assert np.all(np.hypot(*(tracked[:, :2] - now[:, :2]).T) < 0.3)  # near but not exactly the truth
    pos = shields["truepos"].people(t, aligned)[order]
    np.testing.assert_allclose(pos[:, :2], now[:, :2])     # true positions, the tracker's velocities
    np.testing.assert_allclose(pos[:, 2:5], tracked[:, 2:5])
    np.testing.assert_allclose(pos[:, 5:], 0.0)                 # intent "heading": each walks on as it walks
    vel = shields["truevel+speed"].people(t, aligned)[order]
    np.testing.assert_allclose(vel[:, 2:4], now[:, 2:4])   # true velocities, the tracker's positions
    np.testing.assert_allclose(vel[:, :2], tracked[:, :2])
    np.testing.assert_allclose(np.hypot(vel[:, 5], vel[:, 6]), [1.15, 1.15])   # the speed rule on them
    both = shields["truestate"].people(t, aligned)[order]
    np.testing.assert_allclose(both[:, :4], now[:, :4])    # true positions and velocities
    np.testing.assert_allclose(both[:, 4], tracked[:, 4])  # the tracker's assumed radius
    want = shields["tracked+intent"].people(t, aligned)[order]
    np.testing.assert_allclose(want[:, 5:], [[0.0, 1.4], [-0.9, 0.0]])  # the matched person's own intent
    lone = CrowdShield(grid, CrowdShieldSettings(knowledge="tracked+intent"))  # matched to no one
    lone.attach_world(Crowd([[8.5, 8.5, 0.0, 0.0, 0.25]], [[1.4, 0.0, 1.0]]))
    lone.filter(obs(0.0, pose, 0.0, grid, start), (5.0, 5.0), 0.0, 0.0)
    lone.filter(obs(0.1, pose, 0.0, grid, walk(start, 0.1)), (5.0, 5.0), 0.0, 0.0)
    a = lone.tracker.aligned_pose
    p, core = lone.people(0.1, a), lone.core.people(0.1, a)
    assert len(p) == 2
    np.testing.assert_allclose(p[:, :5], core[:, :5])      # the tracker's people, and for them the speed rule
    speed = np.hypot(p[:, 2], p[:, 3])
    np.testing.assert_allclose(p[:, 5:], p[:, 2:4] / speed[:, None] * np.maximum(speed, 1.15)[:, None])
    lone.attach_world(Crowd(np.zeros((0, 5)), np.zeros((0, 3))))   # nobody simulated at all: the same
    np.testing.assert_allclose(lone.people(0.1, a), p)


def corridor_world(seed=5, steps=30):
    from rl2.eval.evaluation import EVAL_SEED_BASE
    from rl2.sim.episode import Task, _scenario_episode
    grid, flows, start, _, settings = _scenario_episode(Task("corridor", 100, 240.0), EVAL_SEED_BASE + seed)
    world = _core.World(grid, settings, flows, 100, np.array([start], dtype=float), seed)
    for _ in range(steps):
        world.step(np.zeros((1, 2)))
    return grid, flows, settings, world


def test_world_intents_and_the_privileged_knowledge():
    grid, flows, settings, world = corridor_world()
    peds = np.asarray(world.pedestrians)
    wants = np.asarray(world.pedestrian_intents)
    assert wants.shape == (len(peds), 3)
    c = settings.crowd
    assert np.all((wants[:, 0] >= c.speed_min) & (wants[:, 0] <= c.speed_max))
    np.testing.assert_allclose(np.hypot(wants[:, 1], wants[:, 2]), 1.0, atol=1e-6)  # unit directions
    # walking people mostly walk where they want to (crowded: not all of them)
    sp = np.hypot(peds[:, 2], peds[:, 3])
    moving = sp > 0.3
    cos = (peds[moving, 2] * wants[moving, 1] + peds[moving, 3] * wants[moving, 2]) / sp[moving]
    assert np.median(cos) > 0.7
    pose = tuple(world.true_poses[0])
    near = np.hypot(peds[:, 0] - pose[0], peds[:, 1] - pose[1]) < 6.0
    assert near.sum() >= 3
    for knowledge, cols in (("true", 5), ("true+intent", 7), ("true+speed", 7)):
        shield = CrowdShield(grid, CrowdShieldSettings(knowledge=knowledge))
        shield.attach_world(world)
        p = shield.people(world.time, pose)
        assert p.shape == (near.sum(), cols)
        np.testing.assert_allclose(p[:, :5], peds[near, :5])  # everyone within 6 m, occluded or not
        if knowledge == "true+intent":   # the World's own intent: speed v0 toward where it heads
            np.testing.assert_allclose(p[:, 5:], wants[near, 1:3] * wants[near, :1])
        if knowledge == "true+speed":    # on along the heading, at least at the prior's speed
            np.testing.assert_allclose(np.hypot(p[:, 5], p[:, 6]), np.maximum(sp[near], 1.15))


def test_routes_guess_who_walks_a_route():
    grid, flows, settings, world = corridor_world()
    pred = _core.CrowdPredictor(grid, settings)
    peds = np.asarray(world.pedestrians)[:, :5]
    assert np.all(pred.routes_of(peds)[:, 0] == -1)            # no routes known: none guessed
    pred.set_routes(flows)
    r = pred.routes_of(peds)
    sp = np.hypot(peds[:, 2], peds[:, 3])
    assert np.all(r[sp < 0.3, 0] == -1)                        # standing people keep standing
    on = r[:, 0] >= 0
    assert on.sum() > 0.3 * len(peds)
    assert np.all(r[on, 2] >= np.maximum(sp[on], 1.15) - 1e-9)  # and speed up to the prior's speed
    assert np.all(r[on, 0] < len(flows))
    # the shield only uses the routes with intent "routes"
    for knowledge, guessed in (("tracked", False), ("tracked+routes", True)):
        shield = CrowdShield(grid, CrowdShieldSettings(knowledge=knowledge))
        shield.set_routes(flows)
        assert (shield.predictor.routes_of(peds)[:, 0] >= 0).any() == guessed
    with pytest.raises(ValueError, match="waypoints"):
        pred.set_routes([_core.Flow([[1.0, 6.0]], spread=1.0, weight=1.0, mode=_core.FlowMode.PINGPONG, name="x")])


def test_study_planners_build_and_read_the_world():
    import os
    from rl2.eval.evaluation import CROWD_STUDY, EVAL_SEED_BASE, MODEL_PLANNERS, planner_factories
    from rl2.sim.episode import Task, run_episode
    model = os.path.join(os.path.dirname(__file__), "..", "..", "models", "ppo", "model.pt")
    made = planner_factories(model)
    assert set(MODEL_PLANNERS) <= set(made) and all(f"rl-crowd:{k}" in made for k in CROWD_STUDY)
    planners = []

    def factory():
        planners.append(made["rl-crowd:true+intent"]())
        return planners[-1]

    r = run_episode(Task("corridor", 100, 20.0), EVAL_SEED_BASE + 7, "rl-crowd:true+intent", factory)
    p = planners[0]
    assert p.shield is not None and p.shield.truth is not None   # the World was handed over
    assert p.shield.cycles > 30 and r.outcome in ("success", "collision", "frozen", "timeout"), (p.shield.cycles, r.outcome)

