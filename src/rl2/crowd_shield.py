"""A crowd-prediction shield under the RL actor (ROS-free): the actor's command stands
unless, rolled forward among the people the lidar shows, it would touch someone.

Each control cycle the scan goes to a PeopleTracker (rl2/people_tracker.h: scan points the
static map does not explain, grouped into bodies, tracked for their velocity). The actor's
command, held for `horizon` seconds, is rolled forward with a CrowdPredictor
(rl2/crowd_prediction.h): the tracked people within `people_radius` walk on along their
heading, speeding up to at least `route_prior.preferred_speed` (1.15 m/s, the simulated
crowd's mean preferred speed: people slowed by the crowd speed up again), and react to the
robot and to each other with the crowd's social force. If its
least predicted gap is above `margin`, the command goes out unchanged; otherwise the shield
takes, among v_samples x w_samples commands reachable within `window` seconds, the one the
privileged reference planner would take (rl2.oracle_planner.rank_rollouts: no predicted
contact first, then progress toward the sub-goal plus clearance), but with what the robot
sees instead of the simulator's state. It sees only what the lidar sees (occluded people
are not there, tracks coast `coast` seconds). Where people go it does not see: by default it
assumes each walks on along its heading at that speed (knowledge "tracked+speed").

What the prediction knows about the people is `knowledge` = "<states>" or "<states>+<intent>",
so that one rule can be measured with more and more of the truth (the crowd-prediction study in
README.md; the privileged ones are evaluation only, like rl2.oracle_planner):
  states  "tracked": the PeopleTracker's (what a robot has); "true": the World's positions and
          velocities of everyone within people_radius, occluded or not (needs attach_world)
  intent  "heading": each walks on as it walks (speed and all); "routes": someone walking along
          one of the scene's routes (set_routes; the places people walk between, a map prior like
          the map) follows it at max(its speed, route_prior.preferred_speed)
          (rl2::RoutePrior); "speed" (the default): on along its heading at max(its speed,
          preferred_speed);
          privileged (states "true" only): "dir": toward where it wants to go (the World's),
          at max(speed, preferred_speed); "v0": along its heading at the speed it wants;
          "intent": both, as the World's crowd has them

    shield = CrowdShield(grid, CrowdShieldSettings())
    shield.set_routes(scenario.core_flows())        # optional: the scene's pedestrian routes
    v, w, why = shield.filter(obs, subgoal, v, w)   # why: "" when the actor's command stands
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Tuple

import numpy as np

from rl2 import _core
from rl2.oracle_planner import OracleSettings, candidate_commands, rank_rollouts


@dataclass
class CrowdShieldSettings:
    horizon: float = 1.0          # [s] how far commands are rolled forward (in World dt steps)
    margin: float = 0.0           # [m] the actor's command stands while its least predicted gap exceeds this
    people_radius: float = 6.0    # [m] tracked people farther than this take no part
    ranking: OracleSettings = field(default_factory=lambda: OracleSettings(v_samples=5, w_samples=7))
                                  # candidate set and ranking of the replacement (window, limits, weights)
    knowledge: str = "tracked+speed"  # what the prediction knows about people (see the module doc)
    route_prior: "_core.RoutePrior" = field(default_factory=lambda: _core.RoutePrior())
                                  # intents "routes", "speed", "dir": who walks a route, the speed assumed

    def validate(self) -> None:
        for name in ("horizon", "people_radius"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"crowd shield: {name} must be positive, got {v!r}")
        if not (math.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"crowd shield: margin must be >= 0, got {self.margin!r}")
        self.route_prior.validate()
        states, intent = self.knowledge_parts()
        if states not in STATES or intent not in INTENTS:
            raise ValueError(f"crowd shield: knowledge must be <states>[+<intent>] with states in {STATES} and "
                             f"intent in {INTENTS}, got {self.knowledge!r}")
        if intent in PRIVILEGED_INTENTS and states != "true":
            raise ValueError(f"crowd shield: intent {intent!r} is the World's: it needs states 'true'")

    def knowledge_parts(self) -> Tuple[str, str]:
        """(states, intent) of `knowledge`; the intent is "heading" when none is named."""
        states, plus, intent = self.knowledge.partition("+")
        return states, intent if plus else "heading"


STATES = ("tracked", "true")
INTENTS = ("heading", "routes", "speed", "dir", "v0", "intent")
PRIVILEGED_INTENTS = ("dir", "v0", "intent")


class CrowdShield:
    def __init__(self, grid: "_core.OccupancyGrid", settings: CrowdShieldSettings = None,
                 world: "_core.WorldSettings" = None, tracker: "_core.PeopleTrackerSettings" = None):
        self.s = settings or CrowdShieldSettings()
        self.s.validate()
        self.world = world or _core.WorldSettings()  # the crowd model and robot kinematics assumed
        self.tracker = _core.PeopleTracker(grid, tracker or _core.PeopleTrackerSettings())
        self.predictor = _core.CrowdPredictor(grid, self.world)
        self.steps = max(1, int(round(self.s.horizon / self.world.dt)))
        self.states, self.intent = self.s.knowledge_parts()
        self.truth = None             # the World, for the privileged knowledge (attach_world)
        self.vetoes = 0               # cycles in which the actor's command was replaced
        self.cycles = 0

    def reset(self) -> None:
        self.tracker.reset()

    def set_routes(self, flows) -> None:
        """The scene's pedestrian routes ([_core.Flow], e.g. Scenario.core_flows()); only intent
        "routes" uses them."""
        if self.intent == "routes":
            self.predictor.set_routes(list(flows), self.s.route_prior)

    def attach_world(self, world) -> None:
        """The in-process World, read by the privileged knowledge (states "true") only."""
        self.truth = world

    def people(self, t: float, pose) -> np.ndarray:
        """People within people_radius of pose at time t as the prediction takes them: [P, 5]
        (x, y, vx, vy, radius; each walks on, or a route, as its intent says) or [P, 7] with an
        intended velocity (ivx, ivy)."""
        if self.states == "true":
            if self.truth is None:
                raise RuntimeError(f"crowd shield: knowledge {self.s.knowledge!r} needs attach_world(world)")
            peds = np.asarray(self.truth.pedestrians, dtype=float).reshape(-1, 7)
            near = np.hypot(peds[:, 0] - pose[0], peds[:, 1] - pose[1]) < self.s.people_radius
            p = peds[near, :5]
            if self.intent in PRIVILEGED_INTENTS:
                wants = np.asarray(self.truth.pedestrian_intents, dtype=float).reshape(-1, 3)[near]
        else:
            p = self.tracker.people(t).reshape(-1, 5)
            p = p[np.hypot(p[:, 0] - pose[0], p[:, 1] - pose[1]) < self.s.people_radius]
        if self.intent in ("heading", "routes"):
            return p
        speed = np.hypot(p[:, 2], p[:, 3])
        heading = p[:, 2:4] / np.maximum(speed, 1e-9)[:, None]
        v0 = wants[:, 0] if self.intent in ("v0", "intent") else np.maximum(speed, self.s.route_prior.preferred_speed)
        to = wants[:, 1:3] if self.intent in ("dir", "intent") else heading
        return np.hstack([p, to * v0[:, None]])

    def filter(self, obs, subgoal, v_cmd: float, w_cmd: float) -> Tuple[float, float, str]:
        """obs: rl2.navigator.Observation (pose, velocity, scan, its angles, time)."""
        lid = self.world.lidar
        pose = np.asarray(obs.pose, dtype=float)
        self.tracker.update(float(obs.time), pose, np.asarray(obs.scan, dtype=np.float32), float(obs.angle_min),
                            float(obs.angle_increment), lid.range_min, lid.range_max)
        self.cycles += 1
        v0, w0 = float(obs.velocity[0]), float(obs.velocity[1])
        cmds = np.vstack([[v_cmd, w_cmd], candidate_commands(self.s.ranking, v0, w0)])
        seq = np.repeat(cmds[:, None, :], self.steps, axis=1)
        clear, poses = self.predictor.predict(pose, v0, w0, self.people(float(obs.time), pose), seq)
        if clear[0].min() > self.s.margin:
            return v_cmd, w_cmd, ""
        self.vetoes += 1
        score, _ = rank_rollouts(self.s.ranking, pose, subgoal, clear, poses[:, -1, 0], poses[:, -1, 1])
        best = int(np.argmax(score))
        return (float(cmds[best, 0]), float(cmds[best, 1]),
                f"crowd shield: predicted gap {clear[0].min():.2f} m within {self.s.horizon:g} s")
