"""The RL local planner at run time, in-process. The work is done by the C++ core:
rl2._core.Controller (rl2/controller.h: the actor - rl2._core.RlPlanner, the same layers and
weights as the torch model - through the command filters - final approach, scan guard, crowd
shield, static guard - to a command within the robot's limits), the class the LocalPlanner
nodelet runs in ROS. Used in-process by the benchmark, the evaluation and imitation, which
plug `RlLocalPlanner` into rl2.nav.navigator.Navigator; the actor it drives is an
rl2.learn.rl_policy.RlPolicy (its core planner, and torch's samples when stochastic).

    from rl2.learn.rl_policy import RlPolicy
    from rl2.nav.rl_planner import RlLocalPlanner
    pol = RlPolicy.from_file("models/ppo/model.pt")
    lp = RlLocalPlanner(pol, crowd_shield=CrowdShieldSettings())   # the controller on that actor
    v, w, err = lp.compute(obs, subgoal, costmap)                   # one scan (10 Hz)
"""

from __future__ import annotations

import math
from typing import Optional, Tuple

import numpy as np

from rl2 import _core
from rl2.nav.crowd_shield import TRACKER_STATES, CrowdShield, CrowdShieldSettings


class RlLocalPlanner:
    """rl2.nav.navigator.LocalPlanner over the core's Controller (rl2/controller.h) with this
    actor: the scan, the navigator's pose estimate (the robot's and the lidar's: the simulated
    lidar sits on the robot's centre), the odometry's (v, w) and the sub-goal (map frame) go in,
    the filtered command comes out - the chain the LocalPlanner nodelet runs in ROS. With
    `static_guard` (the default) commands are checked against the static map once the
    navigator hands it over (set_map; `guard_settings`, default StaticGuardSettings()). With
    `crowd_shield` (rl2.nav.crowd_shield; off by default) the command is first checked against
    the people the lidar shows, rolled forward 1 s with the crowd model, and replaced when it
    would touch someone; privileged knowledge (evaluation only) hands the shield the World's
    people (attach_world). `scan_guard`: the stopping-distance check against the scan
    (rl2/scan_guard.h; the benchmark's rl-shield)."""
    name = "rl"
    uses_costmap = False  # its filters check the scan and the static map, not a costmap

    def __init__(self, policy, static_guard: bool = True,
                 guard_settings: Optional["_core.StaticGuardSettings"] = None,
                 crowd_shield: Optional[CrowdShieldSettings] = None, scan_guard: bool = False,
                 settings: Optional["_core.ControllerSettings"] = None):
        """policy: the actor (rl2.learn.rl_policy.RlPolicy: its core planner, `deterministic`,
        and `sample` when stochastic). settings: the controller's (default
        ControllerSettings(): the simulated robot); the other arguments set its filters over them."""
        self.policy = policy
        cs = settings or _core.ControllerSettings()
        cs.static_guard = static_guard
        if guard_settings is not None:
            cs.guard = guard_settings
        cs.scan_guard = scan_guard
        cs.crowd_shield = crowd_shield is not None
        if crowd_shield is not None:
            crowd_shield.validate()
            cs.shield = crowd_shield.core()
        self.shield_settings = crowd_shield
        self.controller = _core.Controller(policy.planner, cs)
        self.shield: Optional[CrowdShield] = None  # the privileged people's source (evaluation only)
        self.last: Optional["_core.ControlOutput"] = None  # the last cycle's output (steps, notes)
        self.routes = []        # the scene's pedestrian routes, for the crowd shield's prediction
        self.world = None       # the in-process World, for a crowd shield's privileged knowledge only
        self._obs = None
        lid = _core.LidarSettings()  # the simulated lidar's limits (Observation carries no range_min / max)
        self._range_limits = (lid.range_min, lid.range_max)

    @property
    def guard(self):
        """The static guard (None when off or before the map)."""
        return self.controller.static_guard

    @property
    def guard_scale(self) -> float:
        """The speed fraction the static guard kept on the last command (1: unchanged)."""
        step = self.last.steps.get("static_guard") if self.last is not None else None
        return step.value if step is not None else 1.0

    @property
    def shield_note(self) -> str:
        """Why the crowd shield replaced the last command ("" if it did not)."""
        step = self.last.steps.get("crowd_shield") if self.last is not None else None
        return step.note if step is not None and step.changed else ""

    def set_routes(self, flows) -> None:
        """The scene's pedestrian routes ([_core.Flow]), for a crowd shield with intent "routes"."""
        self.routes = list(flows)
        self.controller.set_routes(self.routes)

    def attach_world(self, world) -> None:
        """The in-process World, for a crowd shield whose knowledge is privileged ("true...")."""
        self.world = world
        if self.shield is not None:
            self.shield.attach_world(world)

    def set_map(self, grid: "_core.OccupancyGrid") -> None:
        """The static map (the navigator's): the guard's distance field, the shield's tracker."""
        self.controller.set_map(grid)
        s = self.shield_settings
        if s is not None and s.privileged():
            self.shield = CrowdShield(grid, s, core=self.controller.crowd_shield)
            if self.world is not None:
                self.shield.attach_world(self.world)
            self.controller.set_people_source(self._privileged_people)

    def _privileged_people(self, t: float, given, aligned):
        """The crowd shield's people and pose from the World (study only): the tracker-based
        states at the pose the scan's alignment gives, the World's at the estimate."""
        pose = aligned if self.shield.states in TRACKER_STATES else given
        if self.shield.states == "visible":
            o = self._obs
            self.shield.see(o.scan, o.angle_min, o.angle_increment)
        return self.shield.people(t, pose), pose

    def reset(self, path: np.ndarray) -> None:
        pass  # the scan history carries over re-plans

    def compute(self, obs, subgoal, costmap) -> Tuple[float, float, str]:
        self._obs = obs
        pose = tuple(float(c) for c in obs.pose)
        v0, w0 = float(obs.velocity[0]), float(obs.velocity[1])
        ranges = np.asarray(obs.scan, dtype=np.float32).ravel()
        args = (float(obs.time), pose, v0, w0)
        scan = (ranges, float(obs.angle_min), float(obs.angle_increment), *self._range_limits)
        actor = None
        if not self.policy.deterministic:  # a sampled action for this scan: the scan goes in first
            self.controller.observe(*args, *scan)
            g = np.asarray(subgoal, dtype=float) - np.asarray(pose[:2])
            c, s = math.cos(pose[2]), math.sin(pose[2])
            actor = self.policy.sample(c * g[0] + s * g[1], -s * g[0] + c * g[1], (v0, w0))
        self.last = self.controller.compute(*args, (float(subgoal[0]), float(subgoal[1])), *scan,
                                            actor=actor, observe=actor is None,
                                            localization_doubtful=bool(obs.localization_doubtful))
        return self.last.v, self.last.w, ""
