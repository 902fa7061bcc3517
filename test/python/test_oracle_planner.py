"""rl2.learn.oracle_planner: the privileged reference planner on hand-made situations."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from rl2 import _core
from rl2.eval.evaluation import planner_factories
from rl2.learn.oracle_planner import OraclePlanner, OracleSettings
from rl2.nav.navigator import Observation
from rl2.sim.episode import Task, run_episode


class FakeWorld:
    """What the planner reads from a World: the robot radius, the distance field and the
    pedestrians ([P, 7]: x, y, vx, vy, radius, id, flow)."""

    def __init__(self, pedestrians=()):
        data = np.zeros((200, 200), dtype=np.int8)  # 10 m x 10 m, free, origin (0, 0)
        data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
        self.grid = _core.OccupancyGrid(data, 0.05)
        self.distance_field = _core.DistanceField(self.grid)
        self.settings = SimpleNamespace(robot=SimpleNamespace(radius=0.18))
        self.pedestrians = np.array(pedestrians, dtype=float).reshape(-1, 7)


def observation(v=0.5, w=0.0):
    return Observation(pose=(2.0, 5.0, 0.0), velocity=(v, w), scan=np.full(360, np.inf))


def planner(world, **kw):
    p = OraclePlanner(OracleSettings(**kw))
    p.attach_world(world)
    return p


def test_needs_a_world():
    with pytest.raises(RuntimeError, match="attach_world"):
        OraclePlanner().compute(observation(), (8.0, 5.0), None)


def test_candidates_stay_within_the_limits_and_the_dynamic_window():
    p = OraclePlanner()
    for v0, w0 in ((0.0, 0.0), (0.95, 0.9), (0.5, -1.0)):
        c = p.candidates(v0, w0)
        assert (c[:, 0] >= 0.0).all() and (c[:, 0] <= 1.0).all() and (np.abs(c[:, 1]) <= 1.0).all()
        assert (np.abs(c[:, 0] - v0) <= 0.3 + 1e-9).all() and (np.abs(c[:, 1] - w0) <= 0.9 + 1e-9).all()


def test_free_space_drives_at_the_sub_goal():
    v, w, why = planner(FakeWorld()).compute(observation(0.5), (8.0, 5.0), None)
    assert v == pytest.approx(0.8) and abs(w) < 0.2 and why == ""


def test_steers_off_the_line_of_a_person_walking_at_it():
    # a person 1.2 m ahead on the robot's line walking at it at 1.2 m/s: driving straight
    # touches them within the 0.5 s horizon (gap 1.2 - 0.25 - 0.18 = 0.77 m, closing >= 1.5 m/s)
    ped = [3.2, 5.0, -1.2, 0.0, 0.25, 1, 0]
    p = planner(FakeWorld([ped]))
    straight_score, straight_clear = p.evaluate(observation(0.5), (8.0, 5.0), np.array([[0.8, 0.0]]))
    assert straight_clear[0] <= 0.0 and straight_score[0] < -900
    v, w, _ = p.compute(observation(0.5), (8.0, 5.0), None)
    _, clear = p.evaluate(observation(0.5), (8.0, 5.0), np.array([[v, w]]))
    assert clear[0] > 0.0
    assert abs(w) > 0.2 or v < 0.5  # turned away or slowed down
    # judged as standing (positions only), the same person leaves the straight line open
    still = planner(FakeWorld([ped]), predict=False)
    _, clear_still = still.evaluate(observation(0.5), (8.0, 5.0), np.array([[0.8, 0.0]]))
    assert clear_still[0] > 0.0


def test_episodes_give_the_planner_the_world():
    made = []

    def make():
        made.append(planner_factories(None)["oracle"]())
        return made[-1]

    r = run_episode(Task("open_crossing", 0, 60.0), 10_000_000, "oracle", make)
    assert made and made[0].world is not None
    assert r.outcome == "success" and r.path_length > 10.0
    assert math.isfinite(r.speed) and r.speed > 0.5


def test_world_model_scores_candidates_by_the_worlds_own_rollout():
    from rl2.sim.episode import _open_crossing
    grid, flows, start, goal = _open_crossing(10_000_001, 0)
    world = _core.World(grid, _core.WorldSettings(), flows, 0, np.array([start], dtype=float), 1)
    # 0.6 m from the room's west wall, facing it
    x0 = float(world.distance_field.at(np.array([[start[0], start[1]]]))[0])
    world.reset_robot(0, np.array([start[0] - x0 + 0.6, start[1], math.pi]))
    x, y, th = world.true_poses[0]
    assert world.distance_field.at(np.array([[x, y]]))[0] == pytest.approx(0.6, abs=0.06)
    p = planner(world, horizon=1.0, world_model=True)
    obs = Observation(pose=(x, y, th), velocity=(0.0, 0.0), scan=np.full(360, np.inf))
    cmds = np.array([[1.0, 0.0], [0.2, 1.0], [0.0, 0.0]])
    score, clear = p.evaluate(obs, (x - 5.0, y), cmds)
    # at rest, 1 m/s^2: 0.5 m in 1 s reaches the wall (0.6 - 0.18 = 0.42 m of room)
    assert clear[0] <= 0.0 and score[0] < -900
    assert clear[1] > 0.0 and clear[2] > 0.0 and score[1] > -900
    # the same figures as rolling the World itself
    seq = np.repeat(cmds[:, None, :], 10, axis=1)
    np.testing.assert_allclose(clear, world.predict_clearance(0, seq)[0].min(axis=1))
    with pytest.raises(ValueError, match="dt"):
        planner(world, world_model=True, step=0.05).evaluate(obs, (x - 5.0, y), cmds)


def test_world_model_oracle_crosses_the_open_area():
    make = lambda: OraclePlanner(OracleSettings(horizon=1.0, world_model=True))  # noqa: E731
    r = run_episode(Task("open_crossing", 30, 60.0), 10_000_002, "oracle", make)
    assert r.outcome == "success", r.outcome


def test_vetoed_actor_keeps_a_safe_command_and_replaces_a_contact():
    from rl2.learn.oracle_planner import VetoedActor

    class Actor:  # stands in for RlLocalPlanner: always full speed ahead
        def compute(self, obs, subgoal, costmap):
            return 0.8, 0.0, ""

    class Stub:   # the oracle's interface: candidates and their (score, least clearance)
        def __init__(self, least_first):
            self.least_first = least_first

        def candidates(self, v0, w0):
            return np.array([[0.3, 0.5], [0.0, 0.0]])

        def evaluate(self, obs, subgoal, cmds):
            return np.array([0.0, 2.0, 1.0]), np.array([self.least_first, 0.2, 0.1])

    safe = VetoedActor(Actor(), Stub(0.05))
    assert safe.compute(observation(), (8.0, 5.0), None) == (0.8, 0.0, "") and safe.vetoes == 0
    hit = VetoedActor(Actor(), Stub(-0.01))
    v, w, why = hit.compute(observation(), (8.0, 5.0), None)
    assert (v, w) == (0.3, 0.5) and "vetoed" in why and hit.vetoes == 1
