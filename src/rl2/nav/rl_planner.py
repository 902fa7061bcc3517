"""The RL local planner at run time. The work is done by the C++ core: rl2._core.RlPlanner
(scan history, the network - the same layers and weights as the torch model, one
observation per call -, critic scores) and rl2._core.Controller (rl2/controller.h: the actor
through the command filters - final approach, scan guard, crowd shield, static guard - to a
command within the robot's limits), the classes the LocalPlanner nodelet runs in ROS; torch
only loads .pt checkpoints and samples stochastic actions. Used in-process by the benchmark,
the evaluation and imitation, which plug `RlLocalPlanner` into rl2.navigator.Navigator.

    from rl2.rl_planner import RlLocalPlanner, RlPolicy
    pol = RlPolicy.from_file("models/ppo/model.pt")
    lp = RlLocalPlanner(pol, crowd_shield=CrowdShieldSettings())   # the controller on that actor
    v, w, err = lp.compute(obs, subgoal, costmap)                   # one scan (10 Hz)
    values = pol.score_goals(goals_in_robot_frame_xy, (v_now, w_now))  # the critic, same scans
"""

from __future__ import annotations

import math
import os
from typing import Optional, Sequence, Tuple

import numpy as np
import torch

from rl2 import _core
from rl2.crowd_shield import TRACKER_STATES, CrowdShield, CrowdShieldSettings
from rl2.observation import PolicyConfig
from rl2.policy import ActorCritic, load
from rl2.rollout_policy import network_settings, network_weights

_PACKAGE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_MODEL = os.path.join(_PACKAGE_DIR, "models", "ppo", "model.pt")


class RlPolicy:
    """One robot's RL actor-critic: rl2._core.RlPlanner (scan history, the actor's mean command,
    the final-approach rule, critic scores) plus, when the torch model is at hand, stochastic
    actions. `from_file` takes a torch checkpoint (.pt) or its safetensors export
    (.safetensors, no torch needed: deterministic only). `act` is the actor alone (and its
    final-approach rule); RlLocalPlanner runs it through the controller's filters."""

    def __init__(self, model: Optional[ActorCritic], deterministic: bool = True, final_approach: bool = True,
                 planner: Optional["_core.RlPlanner"] = None):
        if model is None and planner is None:
            raise ValueError("RlPolicy needs a torch model or a core planner")
        self.model = model.eval() if model is not None else None
        if planner is None:
            s = _core.RlPlannerSettings()
            s.network = network_settings(model.cfg)
            s.max_range = model.cfg.max_range
            s.frame_stride = model.cfg.frame_stride
            s.final_approach = final_approach
            planner = _core.RlPlanner(s, network_weights(model))  # a copy: later changes to model's weights are not seen
        self.planner = planner
        ns = planner.settings.network
        self.cfg = model.cfg if model is not None else PolicyConfig(
            beams=ns.beams, frames=ns.frames, frame_stride=planner.settings.frame_stride,
            max_range=planner.settings.max_range, v_max=ns.v_max, w_max=ns.w_max,
            goal_scale=ns.goal_scale, goal_clip=ns.goal_clip)
        if not deterministic and self.model is None:
            raise ValueError("stochastic actions need the torch checkpoint (.pt), not its safetensors export")
        self.deterministic = deterministic
        # the rule applied after a sampled action (the C++ planner applies it to the mean itself)
        self._final = _core.FinalApproach(planner.settings.final) if planner.settings.final_approach else None

    @classmethod
    def from_file(cls, path: str = DEFAULT_MODEL, deterministic: bool = True,
                  final_approach: bool = True) -> "RlPolicy":
        if path.endswith(".safetensors"):
            return cls(None, deterministic, final_approach, planner=_core.RlPlanner.from_file(path, final_approach))
        return cls(load(path), deterministic, final_approach)

    @property
    def frames(self) -> Optional[np.ndarray]:
        """[frames, beams] the network's input in [0, 1] (None before the first scan)."""
        return self.planner.frames if self.planner.has_scan else None

    @property
    def ranges(self) -> Optional[np.ndarray]:
        """The latest scan [m] in the training layout (None before the first scan)."""
        return self.planner.ranges if self.planner.has_scan else None

    def reset(self) -> None:
        self.planner.reset()

    def push_scan(self, ranges: np.ndarray, angle_min: float = -math.pi,
                  angle_increment: float = 2 * math.pi / 360) -> None:
        """Adds one scan (REP 117 ranges). Scans with another beam count or start angle are
        resampled to the training layout (nearest beam by angle); angles the scan does
        not cover read as max range. ValueError("bad scan: ...") for an unusable one
        (rl2._core.scan_problem: no readings, bad angles, mostly NaN)."""
        self.planner.push_scan(np.asarray(ranges, dtype=np.float32).ravel(), float(angle_min), float(angle_increment))

    def _inputs(self, vel: Sequence[float]):
        """The observation as torch tensors ([1, frames, beams], [1, 2])."""
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        v = np.asarray(vel, dtype=np.float32).reshape(1, 2)
        return torch.from_numpy(self.frames[None].copy()), torch.from_numpy(v)

    def act(self, goal_xy: Sequence[float], vel: Sequence[float]) -> Tuple[float, float]:
        """Goal in the robot frame [m] and the measured (v, w) -> the actor's command (v, w):
        its mean (or a sample) through the final-approach rule when it is on."""
        gx, gy = (float(c) for c in np.asarray(goal_xy, dtype=float).reshape(2))
        v_now, w_now = (float(c) for c in np.asarray(vel, dtype=float).reshape(2))
        if not (math.isfinite(gx) and math.isfinite(gy)):
            raise ValueError(f"goal {goal_xy} is not finite")
        if not (math.isfinite(v_now) and math.isfinite(w_now)):
            raise ValueError(f"velocity {vel} is not finite")
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        if self.deterministic:
            return self.planner.act(gx, gy, v_now, w_now)
        cmd_v, cmd_w = self.sample(gx, gy, (v_now, w_now))
        if self._final is not None:
            cmd_v, cmd_w = self._final.filter(cmd_v, cmd_w, float(np.float32(gx)), float(np.float32(gy)))
        return cmd_v, cmd_w

    def sample(self, gx: float, gy: float, vel: Sequence[float]) -> Tuple[float, float]:
        """A stochastic action of the torch actor (no final-approach rule) for the latest scans."""
        scans, v = self._inputs(vel)
        with torch.no_grad():
            a, _, _, _ = self.model.act(scans, torch.tensor([[gx, gy]], dtype=torch.float32), v, deterministic=False)
        return float(a[0, 0]), float(a[0, 1])

    def score_goals(self, goals_xy: np.ndarray, vel: Sequence[float]) -> np.ndarray:
        """[K, 2] candidate goals in the robot frame [m] -> [K] critic values (higher: the
        robot is more likely to get there soon from what it sees now)."""
        g = np.asarray(goals_xy, dtype=np.float32).reshape(-1, 2)
        if not np.all(np.isfinite(g)):
            raise ValueError("candidate goals must be finite")
        if len(g) == 0:
            return np.zeros(0, dtype=np.float32)
        v_now, w_now = (float(c) for c in np.asarray(vel, dtype=float).reshape(2))
        if not (math.isfinite(v_now) and math.isfinite(w_now)):
            raise ValueError(f"velocity {vel} is not finite")
        if not self.planner.has_scan:
            raise RuntimeError("no scan yet: call push_scan first")
        return self.planner.score_goals(g, v_now, w_now)


class RlLocalPlanner:
    """rl2.navigator.LocalPlanner over the core's Controller (rl2/controller.h) with this
    actor: the scan, the navigator's pose estimate (the robot's and the lidar's: the simulated
    lidar sits on the robot's centre), the odometry's (v, w) and the sub-goal (map frame) go in,
    the filtered command comes out - the chain the LocalPlanner nodelet runs in ROS. With
    `static_guard` (the default) commands are checked against the static map once the
    navigator hands it over (set_map; `guard_settings`, default StaticGuardSettings()). With
    `crowd_shield` (rl2.crowd_shield; off by default) the command is first checked against
    the people the lidar shows, rolled forward 1 s with the crowd model, and replaced when it
    would touch someone; privileged knowledge (evaluation only) hands the shield the World's
    people (attach_world). `scan_guard`: the stopping-distance check against the scan
    (rl2/scan_guard.h; the benchmark's rl-shield)."""
    name = "rl"

    def __init__(self, policy: RlPolicy, static_guard: bool = True,
                 guard_settings: Optional["_core.StaticGuardSettings"] = None,
                 crowd_shield: Optional[CrowdShieldSettings] = None, scan_guard: bool = False,
                 settings: Optional["_core.ControllerSettings"] = None):
        """settings: the controller's (default ControllerSettings(): the simulated robot); the
        other arguments set its filters over them."""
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
                                            actor=actor, observe=actor is None)
        return self.last.v, self.last.w, ""
