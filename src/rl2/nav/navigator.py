"""The navigator: move_base's logic without ROS (goal checks, global planning at a
planner frequency, sub-goals, a pluggable local planner, rotate-in-place recovery when
stuck or when localization is doubtful - stuck against something, it turns its back to
the open side and backs away from it instead, as nav2's back-up behaviour - and the result
with a reason).

The rospy node `scripts/navigator` wraps it as the `move_base` action server; the
benchmark and tests drive it in-process. Its costmaps and global plans come through
`CostmapsAndPlanner`: in-process `OwnCostmaps` (updated with every scan here), in the ROS
graph the Costmap nodelet that owns them (scripts/navigator's client). Local planners
implement `LocalPlanner`:
`DwaLocalPlanner` here, `rl2.nav.rl_planner.RlLocalPlanner` (the RL actor in-process), or
`ExternalLocalPlanner` (the RL actor in the LocalPlanner nodelet, `/local_planner`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Callable, Optional, Protocol, Sequence, Tuple

import numpy as np

from rl2 import _core
from rl2.nav.observation import scan_problem


class Status(Enum):
    IDLE = "idle"
    ACTIVE = "active"
    RECOVERING = "recovering"
    SUCCEEDED = "succeeded"
    ABORTED = "aborted"
    PREEMPTED = "preempted"


@dataclass
class NavigatorSettings:
    planner_frequency: float = 1.0      # [Hz] global re-plans (0 = plan once per goal)
    controller_frequency: float = 10.0  # [Hz] local planner cycles
    xy_goal_tolerance: float = 0.3      # [m] goal reached (by the estimate) within this distance: inside the
                                        # paper's 0.5 m success radius, leaving 0.2 m for localization error
    planner_tolerance: float = 0.5      # [m] a goal in an obstacle may move this far
    subgoal_lookahead: float = 3.0      # [m] sub-goal distance along the path
    local_window: float = _core.DEFAULT_LOCAL_WINDOW  # [m] rolling local costmap size (rl2/costmap.h)
    stuck_timeout: float = 10.0         # [s] without progress -> recovery
    stuck_progress: float = 0.3         # [m] distance that counts as progress
    rotate_speed: float = 1.0           # [rad/s] rotate-in-place recovery
    backup_distance: float = 0.25       # [m] stuck next to an obstacle: back away this far (0: never)
    backup_speed: float = 0.1           # [m/s] reversing speed (the base allows down to -0.2)
    backup_near: float = 0.35           # [m] "next to": scan returns this close (any bearing)
    max_recoveries: int = 3             # recoveries per goal before ABORTED
    controller_patience: float = 15.0   # [s] move_base's: no valid control this long (no scan, bad scans, no
                                        # pose, no costmap) -> ABORTED with the reason (0: wait for ever)
    planner_patience: float = 0.0       # [s] move_base's: no plan to the goal for this long (re-planned at
                                        # planner_frequency, the robot stopped) -> ABORTED with the reason;
                                        # 0: at once (move_base's default is 5 s; the benchmark's tables ran with 0)
    planner: str = "dwa"                # local planner name
    recovery: str = "rotate"            # when localization is doubtful: rotate (in place) | rl2 | none

    def validate(self) -> None:
        for name in ("controller_frequency", "xy_goal_tolerance", "subgoal_lookahead", "local_window",
                     "stuck_timeout", "stuck_progress", "rotate_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"navigator: {name} must be positive, got {v!r}")
        if self.recovery not in ("rotate", "rl2", "none"):
            raise ValueError(f"navigator: recovery must be rotate, rl2 or none, got {self.recovery!r}")
        if not (self.planner_frequency >= 0 and self.planner_tolerance >= 0 and self.max_recoveries >= 0):
            raise ValueError("navigator: planner_frequency, planner_tolerance and max_recoveries must be >= 0")
        for name in ("backup_distance", "backup_speed", "backup_near", "controller_patience", "planner_patience"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"navigator: {name} must be >= 0, got {v!r}")
        if self.backup_distance > 0 and self.backup_speed <= 0:
            raise ValueError("navigator: backup_speed must be positive when backup_distance is")

    @classmethod
    def from_dict(cls, d: dict) -> "NavigatorSettings":
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"navigator: unknown parameters {sorted(unknown)}")
        s = cls(**d)
        s.validate()
        return s


@dataclass
class Observation:
    """What the navigator sees each control cycle (map frame)."""
    pose: Tuple[float, float, float]       # estimated pose (localizer)
    velocity: Tuple[float, float]          # measured (v, w)
    scan: np.ndarray                       # ranges, REP 117
    angle_min: float = -math.pi
    angle_increment: float = 2 * math.pi / 360
    time: float = 0.0                      # [s]
    localization_doubtful: bool = False    # the mode switcher's verdict (baseline: rotate)


class LocalPlanner(Protocol):
    name: str
    uses_costmap: bool  # reads the local costmap (compute's third argument; absent: True)

    def reset(self, path: np.ndarray) -> None: ...

    def compute(self, obs: Observation, subgoal: Tuple[float, float], costmap: "_core.Costmap") -> Tuple[float, float, str]:
        """-> (v, w, error text or '')."""


class DwaLocalPlanner:
    name = "dwa"
    uses_costmap = True

    def __init__(self, settings: Optional["_core.DwaSettings"] = None):
        self.dwa = _core.DwaPlanner(settings or _core.DwaSettings())

    def reset(self, path: np.ndarray) -> None:
        self.dwa.set_plan(path)

    def compute(self, obs, subgoal, costmap):
        ok, v, w, err = self.dwa.compute_velocity(costmap, obs.pose, obs.velocity[0], obs.velocity[1])
        return (v, w, "") if ok else (0.0, 0.0, err)


class ExternalLocalPlanner:
    """The local planner runs in another process: the LocalPlanner nodelet (the RL actor)
    drives /cmd_vel toward the sub-goal the navigator publishes, so the navigator sends no
    command of its own in normal mode (it still plans, checks goals and rotates in recovery)."""
    name = "rl"
    external = True
    uses_costmap = False
    localization_doubtful = False  # the last cycle's Observation.localization_doubtful (LocalGoal's)

    def reset(self, path: np.ndarray) -> None:
        pass

    def compute(self, obs, subgoal, costmap):
        self.localization_doubtful = bool(obs.localization_doubtful)
        return 0.0, 0.0, ""


class CostmapsAndPlanner(Protocol):
    """Where the navigator's costmaps and global plans come from."""
    local_costmap: Optional["_core.Costmap"]  # the local planner's (None when it reads none)

    def update(self, obs: Observation, scan: np.ndarray) -> str:
        """Brings the costmaps up to this cycle's scan -> '' or why they cannot be used now."""

    def plan(self, start: Tuple[float, float], goal: Tuple[float, float], tolerance: float) -> dict:
        """A global plan -> {"ok": bool, "path": [N, 2] array, "error": str}."""


class OwnCostmaps:
    """In-process (the benchmark, tests): the navigator owns a global costmap and, when its
    local planner reads one, a rolling local window, both updated with every scan, and plans
    on the global one (move_base's arrangement)."""

    def __init__(self, grid: "_core.OccupancyGrid", window: float, costmap_settings: Optional["_core.CostmapSettings"] = None,
                 planner_settings: Optional["_core.PlannerSettings"] = None, local: bool = True,
                 local_costmap_settings: Optional["_core.CostmapSettings"] = None):
        cs = costmap_settings or _core.CostmapSettings()
        self.global_costmap = _core.Costmap(grid, cs)
        self.local_costmap = _core.Costmap(grid, window, local_costmap_settings or cs) if local else None
        self.planner = _core.GlobalPlanner(planner_settings or _core.PlannerSettings())

    def update(self, obs: Observation, scan: np.ndarray) -> str:
        if self.local_costmap is not None:
            self.local_costmap.recentre(obs.pose[0], obs.pose[1])
            self.local_costmap.update_with_scan(obs.pose, scan, obs.angle_min, obs.angle_increment)
        self.global_costmap.update_with_scan(obs.pose, scan, obs.angle_min, obs.angle_increment)
        return ""

    def plan(self, start, goal, tolerance) -> dict:
        return self.planner.plan(self.global_costmap, start, goal, tolerance)


@dataclass
class _Goal:
    x: float
    y: float
    yaw: float
    start_time: float
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    last_plan_time: float = -math.inf
    progress_pose: Tuple[float, float] = (math.nan, math.nan)
    progress_time: float = 0.0
    recoveries: int = 0
    rotated: float = 0.0
    backup_from: Optional[Tuple[float, float]] = None  # where reversing started (None: still turning)
    backup_left: float = 0.0                           # [s] the back-up's time allowance
    blocked_since: Optional[float] = None              # [s] first of the cycles without a valid control
    plan_failed_since: Optional[float] = None          # [s] first failed plan while there is no path


class Navigator:
    def __init__(self, grid: "_core.OccupancyGrid", settings: Optional[NavigatorSettings] = None,
                 local_planner: Optional[LocalPlanner] = None,
                 costmap_settings: Optional["_core.CostmapSettings"] = None,
                 planner_settings: Optional["_core.PlannerSettings"] = None,
                 recovery_target: Optional[Callable[[Observation, Tuple[float, float]], Tuple[float, float]]] = None,
                 maps: Optional[CostmapsAndPlanner] = None,
                 local_costmap_settings: Optional["_core.CostmapSettings"] = None):
        """recovery_target(obs, goal) -> the point to drive to while localization is doubtful
        (recovery rl2: the (RL)^2 selector; called every control cycle, it may change).
        maps: the costmaps and global planner (None: OwnCostmaps from costmap_settings and
        planner_settings, with a local window only when the local planner reads it, configured by
        local_costmap_settings when given, else costmap_settings)."""
        self.s = settings or NavigatorSettings()
        self.s.validate()
        if self.s.recovery == "rl2" and recovery_target is None:
            raise ValueError("navigator: recovery rl2 needs a recovery_target (the recovery-point selector)")
        self.recovery_target = recovery_target
        self.recovery_point: Optional[Tuple[float, float]] = None
        self.grid = grid
        self.local = local_planner or DwaLocalPlanner()
        if maps is not None and any(s is not None for s in (costmap_settings, planner_settings, local_costmap_settings)):
            raise ValueError("navigator: costmap_settings and planner_settings configure its own costmaps, not `maps`")
        self.maps = maps or OwnCostmaps(grid, self.s.local_window, costmap_settings, planner_settings,
                                        local=getattr(self.local, "uses_costmap", True),
                                        local_costmap_settings=local_costmap_settings)
        if hasattr(self.local, "set_map"):  # a local planner that checks against the static map
            self.local.set_map(grid)
        self.status = Status.IDLE
        self.text = ""
        self.goal: Optional[_Goal] = None
        self.subgoal: Optional[Tuple[float, float]] = None
        self.mode = "idle"

    # --- goals ------------------------------------------------------------------------
    def set_goal(self, x: float, y: float, yaw: float = 0.0, now: float = 0.0) -> bool:
        """Accepts a goal (replacing any active one). Returns False and sets ABORTED with
        the reason for goals that are not finite or outside the map; goals inside
        obstacles are checked at the first plan (planner tolerance)."""
        self.subgoal = None
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return self._end(Status.ABORTED, f"goal ({x}, {y}, {yaw}) is not finite")
        cell = self.grid.world_to_cell(np.array([[x, y]]))[0]
        if not self.grid.in_bounds(int(cell[0]), int(cell[1])):
            return self._end(Status.ABORTED, f"goal ({x:.2f}, {y:.2f}) is outside the map")
        self.goal = _Goal(x, y, yaw, now, progress_time=now)
        self.status, self.text, self.mode = Status.ACTIVE, "", "normal"
        return True

    def cancel(self) -> None:
        if self.status in (Status.ACTIVE, Status.RECOVERING):
            self._end(Status.PREEMPTED, "goal cancelled")

    def _end(self, status: Status, text: str) -> bool:
        self.status, self.text, self.mode = status, text, "idle"
        self.goal = None
        return status == Status.SUCCEEDED

    # --- control ----------------------------------------------------------------------
    def step(self, obs: Observation) -> Tuple[float, float]:
        """One control cycle: returns the (v, w) command (zero when not active)."""
        if self.status not in (Status.ACTIVE, Status.RECOVERING) or self.goal is None:
            return 0.0, 0.0
        x, y, yaw = obs.pose
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return self.hold(obs.time, "pose estimate is not finite")
        g = self.goal
        scan = np.asarray(obs.scan, dtype=np.float32)
        bad = scan_problem(scan, obs.angle_min, obs.angle_increment)
        if bad:
            # blind: an empty or mostly-NaN scan would clear the costmaps and let DWA drive
            # into whatever the lidar no longer sees
            return self.hold(obs.time, f"bad scan ({bad})")
        unusable = self.maps.update(obs, scan)
        if unusable:
            return self.hold(obs.time, unusable)
        g.blocked_since = None
        if math.hypot(g.x - x, g.y - y) <= self.s.xy_goal_tolerance:
            self._end(Status.SUCCEEDED, f"goal reached in {obs.time - g.start_time:.1f} s")
            return 0.0, 0.0
        # Progress watchdog (move_base's oscillation / planner patience, in one).
        if not math.isfinite(g.progress_pose[0]) or math.hypot(x - g.progress_pose[0], y - g.progress_pose[1]) > self.s.stuck_progress:
            g.progress_pose, g.progress_time = (x, y), obs.time
        doubtful = obs.localization_doubtful and self.s.recovery != "none"
        if self.s.recovery == "rl2" and (doubtful or self.mode == "recovery: rl2"):
            return self._rl2_step(obs, g, doubtful)
        if self.status == Status.ACTIVE and (doubtful or obs.time - g.progress_time > self.s.stuck_timeout):
            if g.recoveries >= self.s.max_recoveries:
                self._end(Status.ABORTED, f"no progress after {g.recoveries} rotate recoveries")
                return 0.0, 0.0
            g.recoveries += 1
            g.rotated = 0.0
            self.status, self.mode = Status.RECOVERING, "recovery: rotate"
            if not doubtful and self.s.backup_distance > 0 and self._away_from_obstacles(scan, obs) is not None:
                # stuck next to something (a local planner pushing into it would push again
                # after only turning on the spot): turn the back to the open side, back away
                # from it, then let the planner try again
                g.backup_from = None
                g.backup_left = math.pi / abs(self.s.rotate_speed) + self.s.backup_distance / self.s.backup_speed + 2.0
                self.mode = "recovery: back up"
        if self.status == Status.RECOVERING and self.mode == "recovery: back up":
            return self._back_up(obs, scan, g)
        if self.status == Status.RECOVERING:
            g.rotated += abs(self.s.rotate_speed) / self.s.controller_frequency
            if g.rotated >= 2 * math.pi:
                self._resume_normal(obs, g)  # and re-plan after looking around
            return 0.0, self.s.rotate_speed
        # Global plan at planner_frequency (and whenever there is none).
        since_plan = obs.time - g.last_plan_time
        retry = self.s.planner_frequency <= 0 or since_plan >= 1.0 / self.s.planner_frequency
        due = (len(g.path) == 0 and (g.plan_failed_since is None or retry)) or (self.s.planner_frequency > 0 and retry)
        if due:
            r = self.maps.plan((x, y), (g.x, g.y), self.s.planner_tolerance)
            g.last_plan_time = obs.time
            if not r["ok"]:
                if len(g.path) == 0:
                    patience = self.s.planner_patience
                    if g.plan_failed_since is None:
                        g.plan_failed_since = obs.time
                    waited = obs.time - g.plan_failed_since
                    if patience <= 0 or waited >= patience:
                        self._end(Status.ABORTED, r["error"] + (f" for {waited:.1f} s (planner_patience {patience:g} s)"
                                                                if patience > 0 else ""))
                    else:
                        self.text = f"no plan yet ({waited:.1f} of {patience:g} s): {r['error']}"
                    return 0.0, 0.0
            else:
                g.plan_failed_since = None
                g.path = r["path"]
                self.local.reset(g.path)
        elif len(g.path) == 0:
            return 0.0, 0.0  # waiting to re-plan (planner_patience)
        self.subgoal = _core.look_ahead(g.path, x, y, self.s.subgoal_lookahead)
        if obs.localization_doubtful:  # not acted on (recovery none): the local planner drives as on a trusted pose
            obs = replace(obs, localization_doubtful=False)
        v, w, err = self.local.compute(obs, self.subgoal, self.maps.local_costmap)
        self.text = err
        return v, w

    def _rl2_step(self, obs: Observation, g: _Goal, doubtful: bool) -> Tuple[float, float]:
        """(RL)^2 recovery: drive (global plan + local planner) toward the selected recovery
        point, re-selected every cycle, until localization is trusted again."""
        x, y, _ = obs.pose
        if not doubtful:  # re-localized: back to the goal
            self.recovery_point = None
            self._resume_normal(obs, g)
            return self.step(obs)
        target = tuple(self.recovery_target(obs, (g.x, g.y)))
        if self.mode != "recovery: rl2" or target != self.recovery_point or \
                obs.time - g.last_plan_time >= 1.0 / max(self.s.planner_frequency, 1e-9):
            r = self.maps.plan((x, y), target, self.s.planner_tolerance)
            g.last_plan_time = obs.time
            if r["ok"]:
                g.path = r["path"]
                self.local.reset(g.path)
        self.status, self.mode, self.recovery_point = Status.RECOVERING, "recovery: rl2", target
        if len(g.path) == 0 or math.hypot(target[0] - x, target[1] - y) <= self.s.xy_goal_tolerance:
            self.text = "at the recovery point: waiting for re-localization" if len(g.path) else self.text
            return 0.0, 0.0
        self.subgoal = _core.look_ahead(g.path, x, y, self.s.subgoal_lookahead)
        v, w, err = self.local.compute(obs, self.subgoal, self.maps.local_costmap)
        self.text = err
        return v, w

    def _back_up(self, obs: Observation, scan: np.ndarray, g: _Goal) -> Tuple[float, float]:
        """One cycle of the back-up recovery: turn until the back faces away from the close
        returns (within 20 deg), then reverse backup_distance while nothing is close behind;
        then (or when its time is up) back to normal with a fresh plan."""
        x, y, _ = obs.pose
        g.backup_left -= 1.0 / self.s.controller_frequency
        if g.backup_left > 0:
            if g.backup_from is None:
                away = self._away_from_obstacles(scan, obs)
                err = math.atan2(math.sin(away - math.pi), math.cos(away - math.pi)) if away is not None else 0.0
                if abs(err) > math.radians(20):
                    return 0.0, math.copysign(abs(self.s.rotate_speed), err)
                g.backup_from = (x, y)
            moved = math.hypot(x - g.backup_from[0], y - g.backup_from[1])
            if moved < self.s.backup_distance and self._behind_clear(scan, obs):
                return -self.s.backup_speed, 0.0
        self._resume_normal(obs, g)
        return 0.0, 0.0

    def _resume_normal(self, obs: Observation, g: _Goal) -> None:
        """Back to normal driving after a recovery: progress counted from here, a fresh plan."""
        self.status, self.mode = Status.ACTIVE, "normal"
        g.progress_pose, g.progress_time = tuple(obs.pose[:2]), obs.time
        g.last_plan_time = -math.inf

    def _close_returns(self, scan: np.ndarray, obs: Observation) -> np.ndarray:
        """Robot-frame bearings [rad] of the returns closer than backup_near (-inf, REP 117's
        "closer than range_min", counts as close; NaN / +inf as nothing there)."""
        bearing = obs.angle_min + obs.angle_increment * np.arange(len(scan))
        close = (scan == -np.inf) | (np.isfinite(scan) & (scan >= 0) & (scan < self.s.backup_near))
        return np.arctan2(np.sin(bearing[close]), np.cos(bearing[close]))

    def _away_from_obstacles(self, scan: np.ndarray, obs: Observation) -> Optional[float]:
        """Robot-frame direction [rad] away from the close returns (opposite their mean
        bearing vector); None when fewer than 3 (one noisy beam must not decide)."""
        b = self._close_returns(scan, obs)
        if len(b) < 3:
            return None
        return math.atan2(-np.sin(b).sum(), -np.cos(b).sum())

    def _behind_clear(self, scan: np.ndarray, obs: Observation) -> bool:
        """Room to keep reversing: fewer than 3 close returns within +-60 deg of the back."""
        b = self._close_returns(scan, obs)
        return int(np.count_nonzero(np.abs(b) >= 2 * math.pi / 3)) < 3

    def _stop(self, text: str) -> Tuple[float, float]:
        self.text = text
        return 0.0, 0.0

    def hold(self, now: float, reason: str) -> Tuple[float, float]:
        """A cycle without a valid control (the caller has no scan, no pose, ...): stop, and
        after controller_patience of them in a row abort the goal with the reason (move_base's
        controller_patience). Returns the stop command."""
        g = self.goal
        if self.status not in (Status.ACTIVE, Status.RECOVERING) or g is None:
            return 0.0, 0.0
        if g.blocked_since is None:
            g.blocked_since = now
        patience = self.s.controller_patience
        if patience > 0 and now - g.blocked_since > patience:
            self._end(Status.ABORTED, f"{reason} for {now - g.blocked_since:.1f} s (controller_patience {patience:g} s)")
            return 0.0, 0.0
        return self._stop(f"{reason}; stopping")

    @property
    def path(self) -> np.ndarray:
        return self.goal.path if self.goal is not None else np.zeros((0, 2))
