"""The in-process World: crowd sanity, determinism, robot limits, collisions, odometry,
lidar readings, several robots and several worlds."""

import math

import numpy as np
import pytest

from rl2 import _core
from rl2.sim.scenario import load_scenario
from rl2.sim.world import World, step_many


def run(world, steps, cmd=(0.0, 0.0)):
    cmds = np.tile(np.asarray(cmd, dtype=float), (world.num_robots, 1))
    for _ in range(steps):
        world.step_raw(cmds)


@pytest.fixture(scope="module")
def airport250():
    return World.from_scenario("airport", pedestrians=250, seed=4)


@pytest.mark.parametrize("scene", ["corridor", "supermarket", "airport"])
def test_pedestrians_never_enter_walls_and_keep_apart(scene):
    w = World.from_scenario(scene, pedestrians=150, seed=1)
    df = w.core.distance_field
    grid = w.scenario.grid
    min_gap = np.inf
    prev = w.pedestrians
    for step in range(300):
        run(w, 1)
        peds = w.pedestrians
        # Centres stay off obstacle cells, and no move crosses one.
        cells = grid.world_to_cell(peds[:, :2])
        assert np.all((cells >= 0).all(axis=1)), "pedestrian left the map"
        assert np.all(grid.data[cells[:, 1], cells[:, 0]] == 0), f"pedestrian in a wall at step {step}"
        same = prev[:, 5] == peds[:, 5]  # respawned ones jump by design
        d = peds[same, :2] - prev[same, :2]
        lengths = np.hypot(d[:, 0], d[:, 1])
        moving = lengths > 1e-9
        rays = np.c_[prev[same][moving, :2], np.arctan2(d[moving, 1], d[moving, 0])]
        free = w.core.ray_caster.cast_rays(rays)
        assert np.all(free >= lengths[moving] - 1e-6), "a step crossed an obstacle cell"
        assert np.all(df.at(peds[:, :2]) > 0.0)
        if step % 10 == 0:
            diff = peds[:, None, :2] - peds[None, :, :2]
            dist = np.hypot(diff[..., 0], diff[..., 1]) - (peds[:, None, 4] + peds[None, :, 4])
            np.fill_diagonal(dist, np.inf)
            min_gap = min(min_gap, dist.min())
        prev = peds
    # Bodies may touch under pressure, but never substantially overlap.
    assert min_gap > -0.15, min_gap


def test_flows_make_progress():
    w = World.from_scenario("corridor", pedestrians=100, seed=2)
    start = w.pedestrians
    run(w, 200)  # 20 s
    end = w.pedestrians
    same = start[:, 5] == end[:, 5]
    travelled = np.hypot(*(end[same, :2] - start[same, :2]).T)
    speeds = np.hypot(end[:, 2], end[:, 3])
    assert np.median(travelled) > 5.0, np.median(travelled)  # people walk, not jam
    assert 0.4 < speeds.mean() < 1.6, speeds.mean()


def test_same_seed_same_trajectories():
    a = World.from_scenario("supermarket", pedestrians=80, seed=7)
    b = World.from_scenario("supermarket", pedestrians=80, seed=7)
    c = World.from_scenario("supermarket", pedestrians=80, seed=8)
    for w in (a, b, c):
        run(w, 50, (0.3, 0.1))
    np.testing.assert_array_equal(a.pedestrians, b.pedestrians)
    np.testing.assert_array_equal(a.scans, b.scans)
    np.testing.assert_array_equal(a.odom_poses, b.odom_poses)
    assert not np.array_equal(a.pedestrians, c.pedestrians)


def test_pedestrians_react_to_robot():
    sc = load_scenario("corridor", pedestrians=60, seed=3)
    gaps = {}
    for weight in (0.0, 3.0):
        st = sc.world_settings()
        crowd = st.crowd
        crowd.robot_weight = weight
        st.crowd = crowd
        w = World(sc, np.array([[30.0, 6.0, 0.0]]), seed=3, settings=st)
        closest = []
        for _ in range(300):
            run(w, 1)
            p = w.pedestrians
            closest.append((np.hypot(p[:, 0] - 30.0, p[:, 1] - 6.0) - p[:, 4]).min())
        gaps[weight] = np.mean(closest)
    assert gaps[3.0] > gaps[0.0] + 0.05, gaps


def test_scans_rep117_and_lidar_model(airport250):
    w = airport250
    s = w.scans
    assert s.shape == (1, 360) and s.dtype == np.float32
    finite = s[np.isfinite(s)]
    assert np.all((finite >= 0.1) & (finite <= 6.0))
    assert np.all(np.isfinite(s) | (s == np.inf) | (s == -np.inf))
    # The noise-free scan through the batch API agrees within the noise.
    truth = w.core.ray_caster.cast_scans(w.true_poses, circles=w.pedestrians[:, [0, 1, 4]])
    both = np.isfinite(truth) & np.isfinite(s)
    err = s[both] - truth[both]
    assert abs(err.mean()) < 0.02 and 0.03 < err.std() < 0.07


def test_robot_limits_bad_commands_and_collision():
    sc = load_scenario("corridor", pedestrians=0)
    w = World(sc, np.array([[10.0, 6.0, math.pi / 2]]), seed=0)  # facing the north wall, 2 m away
    lim = w.settings.robot
    w.step([[100.0, 50.0]])  # absurd -> clamped, and acceleration-limited
    v, om = w.core.velocities[0]
    assert v == pytest.approx(lim.acc_v * w.dt) and om == pytest.approx(lim.acc_w * w.dt)
    assert w.core.clamped_commands == 1
    w.step([[float("nan"), 0.0]])
    assert w.core.rejected_commands == 1
    assert w.core.velocities[0, 0] < v  # decelerating toward the stop
    hit = []
    for _ in range(100):
        out = w.step([[lim.v_max, 0.0]])
        hit += out.collisions
        if hit:
            break
    assert hit and hit[0]["kind"] == "wall" and hit[0]["by_robot"] is True
    y = w.true_poses[0, 1]
    assert y < 8.0 - lim.radius + 1e-6  # stopped before entering the wall
    assert w.core.velocities[0, 0] == 0.0


def test_a_bumped_robot_can_still_turn_and_back_off():
    sc = load_scenario("corridor", pedestrians=0)
    w = World(sc, np.array([[10.0, 6.0, math.pi / 2]]), seed=0)  # facing the north wall
    lim = w.settings.robot
    for _ in range(100):
        if w.step([[lim.v_max, 0.0]]).collisions:
            break
    for _ in range(50):  # creep on until flush with the wall: each refused step leaves it where it was
        w.step([[0.05, 0.0]])
    flush = w.true_poses[0].copy()
    assert w.step([[0.05, 0.0]]).collisions and w.true_poses[0, 1] == pytest.approx(flush[1], abs=1e-12)
    # Creeping on while turning (what an actor with a pillar dead ahead asks for): the
    # translation is refused, the turn is not.
    for _ in range(10):
        out = w.step([[0.05, lim.w_max]])
    assert out.collisions, "pushing into the wall is still reported"
    assert np.allclose(w.true_poses[0, :2], flush[:2], atol=1e-12)
    assert abs(w.true_poses[0, 2] - flush[2]) > 0.5
    assert w.core.velocities[0, 0] == 0.0
    # Backing off from the wall is allowed and ends the contact.
    for _ in range(30):
        out = w.step([[lim.v_min, 0.0]])
    assert not out.collisions
    assert math.hypot(*(w.true_poses[0, :2] - flush[:2])) > 0.05
    assert w.true_poses[0, 1] < flush[1]

def test_pedestrian_collision_reported():
    sc = load_scenario("corridor", pedestrians=80, seed=5)
    st = sc.world_settings()
    crowd = st.crowd
    crowd.robot_anticipation = 0.0  # people who do not see the robot coming (they dodge it otherwise)
    st.crowd = crowd
    w = World(sc, np.array([[9.0, 6.0, 0.0]]), seed=5, settings=st)
    kinds, causes = set(), set()
    for _ in range(400):
        cs = w.step([[1.0, 0.0]]).collisions  # plough down the corridor
        kinds |= {c["kind"] for c in cs}
        causes |= {c["by_robot"] for c in cs if c["kind"] == "pedestrian"}
    assert "pedestrian" in kinds
    assert causes  # each pedestrian collision says who moved into whom
    # A robot standing still can only be walked into.
    still = World(sc, np.array([[30.0, 6.0, 0.0]]), seed=5)
    for _ in range(600):
        for c in still.step([[0.0, 0.0]]).collisions:
            assert c["kind"] == "pedestrian" and c["by_robot"] is False


def test_odometry_drifts_with_motion_only():
    sc = load_scenario("airport", pedestrians=0)
    w = World(sc, np.array([[30.0, 17.5, 0.0]]), seed=0)
    run(w, 50)
    np.testing.assert_allclose(w.odom_poses, w.true_poses, atol=1e-9)  # standing still: no drift
    run(w, 100, (0.5, 0.3))
    err = np.hypot(*(w.odom_poses[0, :2] - w.true_poses[0, :2]))
    assert 1e-4 < err < 1.5, err
    tw = w.core.odom_twists[0]
    assert tw[0] == pytest.approx(0.5, abs=0.2) and tw[1] == pytest.approx(0.3, abs=0.2)


def test_wheel_slip_makes_odometry_overestimate():
    sc = load_scenario("airport", pedestrians=0)
    st = sc.world_settings()
    o = st.odometry
    o.alpha1 = o.alpha2 = o.alpha3 = o.alpha4 = 0.0
    o.slip_rate, o.slip_fraction = 2.0, 0.5
    st.odometry = o
    w = World(sc, np.array([[10.0, 17.5, 0.0]]), seed=1, settings=st)
    slipped = 0
    for _ in range(100):
        w.step([[0.5, 0.0]])
        slipped += bool(w.core.slipping[0])
    assert slipped > 0
    assert w.odom_poses[0, 0] - 10.0 > w.true_poses[0, 0] - 10.0 + 0.1


def test_several_robots_see_each_other_and_several_worlds():
    sc = load_scenario("airport", pedestrians=20, seed=2)
    w = World(sc, np.array([[20.0, 17.5, 0.0], [22.0, 17.5, math.pi]]), seed=2)
    s = w.scans
    # Beam 180 points straight ahead: each robot sees the other 2 m - 0.18 m away.
    assert s[0, 180] == pytest.approx(2.0 - 0.18, abs=0.2)
    assert s[1, 180] == pytest.approx(2.0 - 0.18, abs=0.2)
    kinds = set()
    for _ in range(40):
        kinds |= {c["kind"] for c in w.step([[0.5, 0.0], [0.5, 0.0]]).collisions}
    assert "robot" in kinds
    worlds = [World.from_scenario("corridor", pedestrians=30, seed=k) for k in range(3)]
    step_many(worlds, [np.array([[0.2, 0.0]])] * 3)
    assert all(x.time == pytest.approx(0.1) for x in worlds)


def test_reset_robot(airport250):
    w = World.from_scenario("airport", pedestrians=10, seed=9)
    run(w, 10, (0.5, 0.0))
    w.reset_robot(0, [30.0, 17.5, 1.0])
    np.testing.assert_allclose(w.true_poses[0], [30.0, 17.5, 1.0])
    np.testing.assert_allclose(w.odom_poses[0], [30.0, 17.5, 1.0])
    with pytest.raises(ValueError, match="not free"):
        w.reset_robot(0, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="cmds"):
        w.core.step(np.zeros((2, 2)))


def test_memory_of_airport_world(airport250):
    assert airport250.core.memory_bytes < 100e6


def test_people_anticipate_robots():
    """Pedestrians judging the robot by its closest approach within 1 s (the default) walk
    into a standing robot far less often than people who only see the distance now."""
    def contacts(anticipation):
        n = 0
        for seed in range(3):
            sc = load_scenario("corridor", pedestrians=100, seed=seed)
            st = sc.world_settings()
            crowd = st.crowd
            crowd.robot_anticipation = anticipation
            st.crowd = crowd
            w = World(sc, np.array([[20.0, 6.0, 0.0], [40.0, 5.5, 0.0]]), seed=seed, settings=st)
            last = set()
            for _ in range(300):
                now = {(c["robot"], c["other"]) for c in w.step([[0.0, 0.0], [0.0, 0.0]]).collisions}
                n += len(now - last)
                last = now
        return n

    blind, seeing = contacts(0.0), contacts(1.0)
    assert blind >= 5, blind
    assert seeing * 3 <= blind, (seeing, blind)


def _respawn_gaps(clearance, seed=3, steps=600):
    """Gaps [m] between the robot's body and each pedestrian the moment it respawns, with a
    robot parked at the edge of the supermarket checkout flow's respawn region."""
    sc = load_scenario("supermarket", pedestrians=100)
    st = sc.world_settings()
    st.crowd.respawn_clearance = clearance
    robot = (33.0, 4.6, 1.5708)  # the region is a 1 m disc around (33.0, 3.0)
    w = _core.World(sc.grid, st, sc.core_flows(), 100, np.array([robot]), seed)
    prev = np.asarray(w.pedestrians)
    gaps = []
    for _ in range(steps):  # the robot parked
        w.step(np.zeros((1, 2)))
        peds = np.asarray(w.pedestrians)
        new = peds[:, 5] != prev[:, 5]
        gaps += list(np.hypot(peds[new, 0] - robot[0], peds[new, 1] - robot[1]) - peds[new, 4] - st.robot.radius)
        prev = peds
    return np.array(gaps)


def test_respawning_pedestrians_do_not_appear_next_to_a_robot():
    # The checkout flow respawns people inside the robot's start region: before
    # respawn_clearance they appeared on a parked robot (a "collision" at t = 0.1 s in 3 of
    # 100 benchmark episodes).
    assert load_scenario("supermarket").world_settings().crowd.respawn_clearance == 1.0
    gaps = _respawn_gaps(1.0)
    assert len(gaps) >= 5, len(gaps)  # people did respawn (the check below is exercised)
    assert gaps.min() >= 1.0 - 1e-9, gaps.min()
    # Without the clearance the same spot gets people closer than that.
    assert _respawn_gaps(0.0).min() < 1.0


def test_predicted_rollouts_match_the_world_and_leave_it_alone():
    w = World.from_scenario("corridor", pedestrians=100, seed=5)
    for _ in range(30):
        w.step([[0.6, 0.0]])
    peds = w.pedestrians.copy()
    cmds = np.zeros((3, 8, 2))
    cmds[0, :, 0] = 0.8
    cmds[1, :, :] = (0.4, 0.6)
    cmds[2, :4, :] = (1.0, -0.5)
    clear, poses = w.predict_clearance(0, cmds)
    assert clear.shape == (3, 8) and poses.shape == (3, 8, 3)
    np.testing.assert_array_equal(w.pedestrians, peds)  # the world did not move
    # driving candidate 1 for real gives the predicted poses (no wheel slip in this scene's settings)
    assert w.settings.odometry.slip_rate == 0.0
    for k in range(8):
        w.step([cmds[1, k]])
        np.testing.assert_allclose(w.true_poses[0], poses[1, k], atol=1e-9)
    with pytest.raises(ValueError, match=r"\[C, K, 2\]"):
        w.predict_clearance(0, np.zeros((3, 2)))
    with pytest.raises(ValueError, match="out of range"):
        w.predict_clearance(1, cmds)
