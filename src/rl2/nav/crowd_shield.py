"""A crowd-prediction shield under the RL actor (ROS-free): the actor's command stands
unless, rolled forward among the people the lidar shows, it would touch someone. The work is
done by the C++ core's rl2._core.CrowdShield (rl2/crowd_shield.h), a filter of the
controller (rl2/controller.h) that the ROS LocalPlanner nodelet (~crowd_shield) and
rl2.nav.rl_planner.RlLocalPlanner run; this module holds its settings as the benchmark names them,
the shield on its own (CrowdShield, for tests and studies) and the evaluation's privileged
variants (the people a controller's shield is handed instead of the tracker's).

Each control cycle the scan goes to a PeopleTracker (rl2/people_tracker.h: scan points the
static map does not explain, grouped into bodies, tracked for their velocity). The actor's
command, held for `horizon` seconds, is rolled forward with a CrowdPredictor
(rl2/crowd_prediction.h): the tracked people within `people_radius` walk on along their
heading, speeding up to at least `route_prior.preferred_speed` (1.15 m/s, the simulated
crowd's mean preferred speed: people slowed by the crowd speed up again), and react to the
robot (`robot_regard` times as much as the crowd model says: the lidar misses the people
behind those it sees, who leave them less room to step aside) and to each other with the
crowd's social force. If its least predicted gap is above
`margin`, the command goes out unchanged; otherwise the shield takes, among the v_samples x
w_samples commands reachable within `ranking.window` seconds (rl2._core.ShieldRanking), the
best by rl2._core.rank_rollouts (no predicted contact first, then progress toward the
sub-goal plus clearance; below them the later contact first, and with
ranking.shallow_contact_first the shallower of contacts at the same step), the rule of the
privileged reference planner (rl2.learn.oracle_planner) with what the robot sees instead of the
simulator's state. It sees only what the lidar sees
(occluded people are not there, tracks coast `tracker.coast` seconds). Where people go it does
not see: by default it assumes each walks on as it walks (knowledge "tracked+heading"), and,
with people_interact False (the default), that people do not push or avoid each other: constant
velocity among themselves, still minding the robot and the walls (docs/studies/
predictor_real_people.md: on recorded people better than the crowd model and the "speed" rule).

What the prediction knows about the people is `knowledge` = "<states>" or "<states>+<intent>",
so that one rule can be measured with more and more of the truth (the crowd-prediction study in
README.md; all but "tracked" are privileged, evaluation only like rl2.learn.oracle_planner, and need
attach_world):
  states  "tracked": the PeopleTracker's (what a robot has); "truepos" / "truevel": the
          tracker's people, each within MATCH_RADIUS of a simulated person given that person's
          true position / velocity (the tracker's error in the other kept); "truestate": both
          (the tracker's choice of whom it sees, its ghosts and its misses kept); "visible": the
          World's positions and velocities of the people within people_radius that this scan
          sees (a beam within the body's angular extent ends within VISIBLE_TOLERANCE of it);
          "true": the same for everyone within people_radius, occluded or not
  intent  "heading" (the default): each walks on as it walks (speed and all); "routes": someone walking along
          one of the scene's routes (set_routes; the places people walk between, a map prior like
          the map) follows it at max(its speed, route_prior.preferred_speed)
          (rl2::RoutePrior); "speed": on along its heading at max(its speed,
          preferred_speed);
          privileged: "dir": toward where it wants to go (the World's), at max(speed,
          preferred_speed); "v0": along its heading at the speed it wants; "intent": both, as
          the World's crowd has them (with the tracker's states: the matched person's; people
          matched to no one keep the "speed" rule)

    shield = CrowdShield(grid, CrowdShieldSettings())
    shield.set_routes(scenario.core_flows())        # optional: the scene's pedestrian routes
    v, w, why = shield.filter(obs, subgoal, v, w)   # why: "" when the actor's command stands
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from rl2 import _core


@dataclass
class CrowdShieldSettings:
    # (every default is the core's, rl2/crowd_shield.h CrowdShieldSettings: the one home)
    horizon: float = _core.CrowdShieldSettings().horizon
                                  # [s] how far commands are rolled forward (in World dt steps)
    veto_horizon: float = _core.CrowdShieldSettings().veto_horizon
                                  # [s] the actor's command is judged over its first this-many seconds
                                  # (0: the whole horizon; rl2/crowd_shield.h)
    margin: float = _core.CrowdShieldSettings().margin
                                  # [m] the actor's command stands while its least predicted gap exceeds this
    spread_rate: float = _core.CrowdShieldSettings().spread_rate
                                  # [m/s] every predicted gap cut by this per second ahead (0: as predicted)
    people_radius: float = _core.CrowdShieldSettings().people_radius
                                  # [m] tracked people farther than this take no part
    robot_regard: float = _core.CrowdShieldSettings().robot_regard
                                  # how much the predicted people mind the robot (x the crowd model's
                                  # robot_weight; rl2/crowd_shield.h): 1 as the model says, 0 not at all
    heading_spread: float = _core.CrowdShieldSettings().heading_spread
                                  # [rad] the people's headings also tried turned by +- this, each step's
                                  # least gap of the three (rl2/crowd_shield.h)
    people_interact: bool = _core.CrowdShieldSettings().people_interact
                                  # the predicted people push and avoid each other (False: each walks on
                                  # minding only the robot and walls; rl2/crowd_shield.h)
    ranking: "_core.ShieldRanking" = field(default_factory=lambda: _core.ShieldRanking())
                                  # candidate set and ranking of the replacement (window, limits, weights)
    knowledge: str = "tracked+heading"  # what the prediction knows about people (see the module doc)
    route_prior: "_core.RoutePrior" = field(default_factory=lambda: _core.RoutePrior())
                                  # intents "routes", "speed", "dir": who walks a route, the speed assumed
    tracker: "_core.PeopleTrackerSettings" = field(default_factory=lambda: _core.PeopleTrackerSettings())

    def validate(self) -> None:
        self.core().validate()
        states, intent = self.knowledge_parts()
        if states not in STATES or intent not in INTENTS:
            raise ValueError(f"crowd shield: knowledge must be <states>[+<intent>] with states in {STATES} and "
                             f"intent in {INTENTS}, got {self.knowledge!r}")

    def knowledge_parts(self) -> Tuple[str, str]:
        """(states, intent) of `knowledge`; the intent is "heading" when none is named."""
        states, plus, intent = self.knowledge.partition("+")
        return states, intent if plus else "heading"

    def privileged(self) -> bool:
        """Whether the knowledge reads the World (evaluation only: needs CrowdShield.attach_world)."""
        states, intent = self.knowledge_parts()
        return states != "tracked" or intent in PRIVILEGED_INTENTS

    def core(self) -> "_core.CrowdShieldSettings":
        """The core shield's settings (the privileged intents are this module's: "heading" there)."""
        c = _core.CrowdShieldSettings()
        c.horizon, c.margin, c.people_radius = self.horizon, self.margin, self.people_radius
        c.veto_horizon = self.veto_horizon
        c.spread_rate = self.spread_rate
        c.robot_regard = self.robot_regard
        c.heading_spread = self.heading_spread
        c.people_interact = bool(self.people_interact)
        intent = self.knowledge_parts()[1]
        c.intent = _core.person_intent(intent if intent in TRACKED_INTENTS else "heading")
        c.route_prior, c.ranking, c.tracker = self.route_prior, self.ranking, self.tracker
        return c


TRACKER_STATES = ("tracked", "truepos", "truevel", "truestate")  # the tracker's people (aligned pose), perhaps corrected
WORLD_STATES = ("visible", "true")                   # the World's people
STATES = (*TRACKER_STATES, *WORLD_STATES)
TRACKED_INTENTS = ("heading", "routes", "speed")   # the core's (rl2::PersonIntent)
INTENTS = (*TRACKED_INTENTS, "dir", "v0", "intent")
PRIVILEGED_INTENTS = ("dir", "v0", "intent")
MATCH_RADIUS = 0.5       # [m] a tracked person is the nearest simulated person within this (the tracker's gate: 0.6)
VISIBLE_TOLERANCE = 0.2  # [m] a beam ending this close to a body's near side sees it (4 x the lidar's noise)


class CrowdShield:
    def __init__(self, grid: "_core.OccupancyGrid", settings: CrowdShieldSettings = None,
                 world: "_core.WorldSettings" = None, actor_limits: Optional[Tuple[float, float]] = None,
                 core: Optional["_core.CrowdShield"] = None):
        """actor_limits: the actor's (v_max, w_max), the candidates' limits (as the controller
        takes them from the network; default: settings.ranking's). core: a core shield to
        wrap (the one a _core.Controller runs, for its privileged people) instead of a new one."""
        self.s = settings or CrowdShieldSettings()
        self.s.validate()
        self.world = world or _core.WorldSettings()  # the crowd model and robot kinematics assumed
        if core is None:
            c = self.s.core()
            if actor_limits is not None:
                r = c.ranking
                r.max_v, r.max_w = (float(x) for x in actor_limits)
                c.ranking = r
            core = _core.CrowdShield(grid, c, self.world)
        self.core = core
        self.states, self.intent = self.s.knowledge_parts()
        self.truth = None             # the World, for the privileged knowledge (attach_world)
        self.privileged = self.s.privileged()
        self._scan = None             # the last filtered scan (ranges, angle_min, angle_increment), for "visible"

    def see(self, ranges, angle_min: float, angle_increment: float) -> None:
        """The scan knowledge "visible" judges who is seen by (filter() sets it itself)."""
        self._scan = (np.asarray(ranges, dtype=float), float(angle_min), float(angle_increment))

    tracker = property(lambda self: self.core.tracker)
    predictor = property(lambda self: self.core.predictor)
    steps = property(lambda self: self.core.steps)        # prediction steps per rollout
    vetoes = property(lambda self: self.core.vetoes)      # cycles in which the actor's command was replaced
    cycles = property(lambda self: self.core.cycles)

    def reset(self) -> None:
        self.core.reset()

    def set_routes(self, flows) -> None:
        """The scene's pedestrian routes ([_core.Flow], e.g. Scenario.core_flows()); only intent
        "routes" uses them."""
        self.core.set_routes(list(flows))

    def attach_world(self, world) -> None:
        """The in-process World, read by the privileged knowledge (states "true") only."""
        self.truth = world

    def people(self, t: float, pose) -> np.ndarray:
        """People within people_radius of pose at time t as the prediction takes them: [P, 7]
        (x, y, vx, vy, radius, intended velocity ivx, ivy; 0, 0 for none: each walks on, or a
        route, as its intent says), or [P, 5] for the World's people without an intent. For the
        tracker's states pose is the one the scan was aligned to (CrowdShield::filter's)."""
        if not self.privileged:
            return self.core.people(float(t), tuple(pose))
        if self.truth is None:
            raise RuntimeError(f"crowd shield: knowledge {self.s.knowledge!r} needs attach_world(world)")
        peds = np.asarray(self.truth.pedestrians, dtype=float).reshape(-1, 7)
        if self.states in TRACKER_STATES:
            p = np.asarray(self.core.people(float(t), tuple(pose)), dtype=float).reshape(-1, 7).copy()
            who, matched = self._match(p, peds)
            if self.states != "tracked":
                cols = {"truepos": slice(0, 2), "truevel": slice(2, 4), "truestate": slice(0, 4)}[self.states]
                p[matched, cols] = peds[who[matched], cols]
            base = p[:, :5]
        else:
            near = np.hypot(peds[:, 0] - pose[0], peds[:, 1] - pose[1]) < self.s.people_radius
            if self.states == "visible":
                near &= self._seen(peds, pose)
            who, matched = np.nonzero(near)[0], np.ones(int(near.sum()), dtype=bool)
            base = peds[near, :5]
            if self.intent in ("heading", "routes"):
                return base
        iv = np.zeros((len(base), 2))
        if self.intent not in ("heading", "routes"):
            speed = np.hypot(base[:, 2], base[:, 3])
            v0 = np.maximum(speed, self.s.route_prior.preferred_speed)
            to = base[:, 2:4] / np.maximum(speed, 1e-9)[:, None]     # the heading (0 for standing people)
            if self.intent in PRIVILEGED_INTENTS:                     # the World's own intents
                wants = np.asarray(self.truth.pedestrian_intents, dtype=float).reshape(-1, 3)
                wants = wants[who] if len(wants) else np.zeros((len(who), 3))   # no one simulated: none matched
                if self.intent in ("v0", "intent"):
                    v0 = np.where(matched, wants[:, 0], v0)
                if self.intent in ("dir", "intent"):
                    to = np.where(matched[:, None], wants[:, 1:3], to)
            iv = to * v0[:, None]
        return np.hstack([base, iv])

    @staticmethod
    def _match(p: np.ndarray, peds: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Each tracked person's nearest simulated person and whether it is within MATCH_RADIUS."""
        if len(p) == 0 or len(peds) == 0:
            return np.zeros(len(p), dtype=int), np.zeros(len(p), dtype=bool)
        d = np.hypot(p[:, None, 0] - peds[None, :, 0], p[:, None, 1] - peds[None, :, 1])
        who = d.argmin(axis=1)
        return who, d[np.arange(len(p)), who] < MATCH_RADIUS

    def _seen(self, peds: np.ndarray, pose) -> np.ndarray:
        """Which of the World's people the last filtered scan, taken at pose, sees."""
        if self._scan is None:
            raise RuntimeError("crowd shield: knowledge 'visible' needs a scan: call filter()")
        ranges, a0, da = self._scan
        n = len(ranges)
        rel = peds[:, :2] - np.asarray(pose[:2], dtype=float)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        bearing = np.mod(np.arctan2(rel[:, 1], rel[:, 0]) - pose[2] - a0, 2 * np.pi)
        centre = np.round(bearing / da).astype(int)
        half = np.ceil(np.arcsin(np.clip(peds[:, 4] / np.maximum(dist, 1e-9), 0.0, 1.0)) / da).astype(int)
        seen = np.zeros(len(peds), dtype=bool)
        for i in np.nonzero(dist < self.s.people_radius)[0]:
            beams = np.arange(centre[i] - half[i], centre[i] + half[i] + 1) % n
            seen[i] = bool(np.any(np.abs(ranges[beams] - (dist[i] - peds[i, 4])) < VISIBLE_TOLERANCE))
        return seen

    def filter(self, obs, subgoal, v_cmd: float, w_cmd: float) -> Tuple[float, float, str]:
        """obs: rl2.nav.navigator.Observation (pose, velocity, scan, its angles, time)."""
        lid = self.world.lidar
        t, pose = float(obs.time), tuple(float(c) for c in obs.pose)
        self.core.observe(t, pose, np.asarray(obs.scan, dtype=np.float32), float(obs.angle_min),
                          float(obs.angle_increment), lid.range_min, lid.range_max)
        v0, w0 = float(obs.velocity[0]), float(obs.velocity[1])
        goal = (float(subgoal[0]), float(subgoal[1]))
        if not self.privileged:
            v, w, vetoed, gap = self.core.filter(t, pose, v0, w0, goal, v_cmd, w_cmd)
        else:
            if self.states in TRACKER_STATES:  # where the scan's alignment to the map puts the robot, as core.filter
                pose = tuple(float(c) for c in self.core.tracker.aligned_pose)
            if self.states == "visible":
                self.see(obs.scan, obs.angle_min, obs.angle_increment)
            v, w, vetoed, gap = self.core.filter_among(self.people(t, pose), pose, v0, w0, goal, v_cmd, w_cmd)
        if not vetoed:
            return v, w, ""
        return v, w, f"crowd shield: predicted gap {gap:.2f} m within {self.s.horizon:g} s"
