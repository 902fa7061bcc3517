"""(RL)^2's mode switcher (ROS-free state machine): normal <-> recovery.

Signals, per localizer update (time t, odometry pose, localizer pose, its covariance and
match score):
- deviation [m]: distance between the localizer's pose and the pose predicted from the
  last trusted fix by odometry (fix ⊕ (odom_at_fix⁻¹ ⊕ odom_now)). Odometry drifts slowly
  but never jumps; a localizer that locks onto the wrong place does.
- covariance [m²]: the trace of the localizer's x/y covariance (σx² + σy²).

Enter recovery when deviation > eta or covariance > eta_c has held for `enter_hold`
seconds, judged on the clock: tick(t) between updates lets the last estimate's condition
run out its hold while the filter is not updating (a frozen robot's filter does not); on
entering because of the deviation, the localizer should restart from
`restart_pose` (the odometry prediction from the last trusted fix; None when only the
covariance test fired: an uncertain filter that has not jumped is left to converge, since a
restart from drifting odometry along a featureless corridor put it confidently in the wrong
place: rl2 lost in 5 of 100 corridor runs against rl's 0, none with this rule). Leave recovery when covariance < eta_rc and the
match score >= min_match have held for `leave_hold` seconds. A fix is trusted (it becomes
the anchor of the odometry prediction) in normal mode when covariance < eta_rc and the
match score agrees; a fix given from outside (the robot's initial pose, a user's "2D Pose
Estimate") is trusted at once (trust()), so the deviation test works from the first
update even when a crowd keeps the match score low at the start. Holds and the gap
between the enter and leave thresholds keep the mode from flapping at a threshold.

Defaults: eta_c 0.2 and eta_rc 0.08 are the paper's Table I; eta is 1.5 m, not the paper's
3.0 (PAPER_ETA): a localizer put 2 m off (a kidnap under 3 m) mostly stays 1.5-3 m off
without help, and with eta 3.0 nothing tells it so (python -m rl2.bench --methods rl2
--kidnap 10,2 --episodes 34: re-localized 71 of 102 with 3.0, 101 of 102 with 1.5), while
in the benchmark's episodes without a kidnap 1.5 m changes next to nothing (README, "Mode
switcher").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

Pose = Tuple[float, float, float]

PAPER_ETA = 3.0  # [m] the paper's Table I deviation threshold (rl2's default is lower: see above)


@dataclass
class SwitcherSettings:
    eta: float = 1.5          # [m] deviation between localizer and odometry prediction -> recovery (paper: 3.0)
    eta_c: float = 0.2        # [m^2] x/y covariance trace -> recovery
    eta_rc: float = 0.08      # [m^2] x/y covariance trace below which recovery ends
    min_match: float = 0.4    # localizer match score needed to trust a fix / end recovery (0.5 is met
                              # only 53-70 % of the time in well-localized 150-pedestrian runs: docs/lost_roc)
    enter_hold: float = 0.5   # [s] an enter condition must hold this long
    leave_hold: float = 1.0   # [s] the leave condition must hold this long

    def validate(self) -> None:
        for name in ("eta", "eta_c", "eta_rc"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"mode switcher: {name} must be positive, got {v!r}")
        if not self.eta_rc < self.eta_c:
            raise ValueError(f"mode switcher: eta_rc ({self.eta_rc}) must be below eta_c ({self.eta_c})")
        if not (0 <= self.min_match <= 1 and self.enter_hold >= 0 and self.leave_hold >= 0):
            raise ValueError("mode switcher: min_match must be in [0, 1] and the holds >= 0")


def compose(a: Pose, b: Pose) -> Pose:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], _wrap(a[2] + b[2]))


def inverse(a: Pose) -> Pose:
    c, s = math.cos(a[2]), math.sin(a[2])
    return (-c * a[0] - s * a[1], s * a[0] - c * a[1], -a[2])


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class ModeSwitcher:
    NORMAL, RECOVERY = "normal", "recovery"

    def __init__(self, settings: Optional[SwitcherSettings] = None):
        self.s = settings or SwitcherSettings()
        self.s.validate()
        self.mode = self.NORMAL
        self.reason = "start"
        self.anchor: Optional[Tuple[Pose, Pose]] = None  # (localizer pose, odometry pose) of the last trusted fix
        self.restart_pose: Optional[Pose] = None
        self.deviation = 0.0
        self.covariance = 0.0
        self._enter_since: Optional[float] = None
        self._leave_since: Optional[float] = None
        self._pending = None  # (reason, odometry prediction, localizer pose, jumped) of the update that began the enter hold

    def trust(self, pose: Pose, odom: Pose) -> None:
        """An externally given fix (initial pose, a user's pose estimate) at odometry pose
        `odom` becomes the anchor of the odometry prediction."""
        vals = (*pose, *odom)
        if len(pose) != 3 or len(odom) != 3 or not all(math.isfinite(v) for v in vals):
            raise ValueError(f"mode switcher: trusted fix needs finite (x, y, yaw) poses, got {pose}, {odom}")
        self.anchor = (tuple(pose), tuple(odom))
        self._enter_since = self._pending = None  # a hold judged against the old anchor is void

    def predicted(self, odom: Pose) -> Optional[Pose]:
        """The pose odometry predicts from the last trusted fix (None before the first)."""
        if self.anchor is None:
            return None
        fix, odom_fix = self.anchor
        return compose(fix, compose(inverse(odom_fix), odom))

    def update(self, t: float, odom: Pose, pose: Pose, cov_xx: float, cov_yy: float, match: float = 1.0) -> bool:
        """Feeds one localizer update; returns True when the mode changed (see .mode, .reason)."""
        vals = (t, *odom, *pose, cov_xx, cov_yy, match)
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"mode switcher: non-finite input {vals}")
        s = self.s
        self.covariance = max(cov_xx, 0.0) + max(cov_yy, 0.0)
        pred = self.predicted(odom)
        self.deviation = math.hypot(pose[0] - pred[0], pose[1] - pred[1]) if pred is not None else 0.0
        if self.mode == self.NORMAL:
            why = []
            if self.deviation > s.eta:
                why.append(f"localizer is {self.deviation:.2f} m from the odometry prediction (> {s.eta})")
            if self.covariance > s.eta_c:
                why.append(f"covariance {self.covariance:.3f} m^2 (> {s.eta_c})")
            if why:
                self._enter_since = t if self._enter_since is None else self._enter_since
                self._pending = ("; ".join(why), pred, pose, self.deviation > s.eta)
                if t - self._enter_since >= s.enter_hold - 1e-9:
                    return self._enter(pred)
            else:
                self._enter_since = self._pending = None
                if self.covariance < s.eta_rc and match >= s.min_match:
                    self.anchor = (pose, odom)
            return False
        # recovery
        if self.covariance < s.eta_rc and match >= s.min_match:
            self._leave_since = t if self._leave_since is None else self._leave_since
            if t - self._leave_since >= s.leave_hold - 1e-9:
                self.mode = self.NORMAL
                self.reason = f"re-localized: covariance {self.covariance:.3f} m^2 (< {s.eta_rc}), match {match:.2f}"
                self.anchor = (pose, odom)
                self.restart_pose = None
                self._leave_since = None
                return True
        else:
            self._leave_since = None
        return False

    def tick(self, t: float, odom: Optional[Pose] = None) -> bool:
        """Judges the enter hold on the clock between localizer updates: the last update's
        estimate stands until the next one, so when its enter condition has held for
        enter_hold seconds by time t the switcher enters recovery now, even if the filter has
        not updated since (it updates on motion only, and a robot that froze right after a
        jump never moves to trigger one). `odom` (now) refreshes the restart pose's odometry
        prediction. Leaving recovery still needs updates. Returns True when the mode changed."""
        if not math.isfinite(t) or (odom is not None and (len(odom) != 3 or not all(math.isfinite(v) for v in odom))):
            raise ValueError(f"mode switcher: non-finite tick input t={t!r}, odom={odom!r}")
        if self.mode != self.NORMAL or self._enter_since is None or self._pending is None:
            return False
        if t - self._enter_since < self.s.enter_hold - 1e-9:
            return False
        pred = self.predicted(odom) if odom is not None else self._pending[1]
        return self._enter(pred)

    def _enter(self, pred: Optional[Pose]) -> bool:
        reason, _, pose, jumped = self._pending
        self.mode, self.reason = self.RECOVERY, reason
        self.restart_pose = (pred if pred is not None else pose) if jumped else None
        self._enter_since = self._leave_since = self._pending = None
        return True
