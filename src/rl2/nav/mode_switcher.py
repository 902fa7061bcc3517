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

Veto (veto_ratio > 0, given a scan scorer): a deviation can also be the odometry's
fault. After ~30 m in a crowd that keeps the match score low there is no trusted fix and
the prediction drifts 1.5-2 m while the filter tracks well; restarting the filter at the
prediction then puts it in the wrong place. So before a deviation enters recovery, the
scan's likelihood (the localizer's beam model) is searched near both poses (VETO_SEARCH);
when the localizer's pose explains the scan at least veto_ratio times better than the
prediction, and the deviation grew gradually (since the last fix the localizer never moved
more than jump_step against the prediction in one update: drift creeps, a filter that locks
onto another place or is kidnapped jumps), the alarm is a drift alarm: the localizer's pose
becomes the trusted fix and the mode stays normal. An alarm that also has a covariance
reason is never vetoed. (Along the corridor's featureless middle a localizer put 4 m off fit
the scan 1.5 times better than the right prediction once: the jump rule keeps such a kidnap
from being vetoed.)

Defaults: eta_c 0.2 and eta_rc 0.08 are the paper's Table I; eta is 1.5 m, not the paper's
3.0 (PAPER_ETA): a localizer put 2 m off (a kidnap under 3 m) mostly stays 1.5-3 m off
without help, and with eta 3.0 nothing tells it so (python -m rl2.eval.bench --methods rl2
--kidnap 10,2 --episodes 34: re-localized 71 of 102 with 3.0, 101 of 102 with 1.5), while
in the benchmark's episodes without a kidnap 1.5 m changes next to nothing (README, "Mode
switcher"). veto_ratio 1.25 and jump_step 0.5 m (rl2's; the paper has no veto): at the
deviation alarms of the benchmark's 4 m and 2 m kidnap runs (tools/studies/veto_report) the 305
jumps had fit ratios 0.02-1.51 and one-update steps of 1.7-38 m, the 39 drift alarms of
those runs and of the 100-pedestrian table ratios 1.41-15.4 and steps <= 0.08 m (README,
"Veto measured").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, List, NamedTuple, Optional, Tuple

import numpy as np

Pose = Tuple[float, float, float]
Scorer = Callable[[np.ndarray], np.ndarray]  # [N, 3] poses -> [N] scan likelihoods (higher: better fit)

PAPER_ETA = 3.0  # [m] the paper's Table I deviation threshold (rl2's default is lower: see above)

# The veto's search around each pose: x, y offsets [m] and yaw offsets [rad] (5 x 5 x 5 poses),
# wide enough for the heading and position error of a drifted prediction to be searched out.
VETO_SEARCH = np.array([(dx, dy, dw) for dx in (-0.4, -0.2, 0.0, 0.2, 0.4) for dy in (-0.4, -0.2, 0.0, 0.2, 0.4)
                        for dw in (-0.1, -0.05, 0.0, 0.05, 0.1)])


class AlarmFit(NamedTuple):
    """A deviation alarm as the veto judged it: the scan's best likelihood near the
    localizer's pose and near the odometry prediction."""
    t: float
    pose: Pose          # the localizer's
    predicted: Pose     # the odometry prediction's
    at_pose: float
    at_predicted: float
    max_step: float     # [m] the largest one-update move of the localizer against the prediction since the fix
    vetoed: bool


class _Pending(NamedTuple):
    """The update whose enter condition the hold is judging (the latest one that had it)."""
    reason: str
    predicted: Optional[Pose]  # the odometry prediction
    pose: Pose                 # the localizer's
    jumped: bool               # deviation > eta
    odom: Pose
    uncertain: bool            # covariance > eta_c too


@dataclass
class SwitcherSettings:
    eta: float = 1.5          # [m] deviation between localizer and odometry prediction -> recovery (paper: 3.0)
    eta_c: float = 0.2        # [m^2] x/y covariance trace -> recovery
    eta_rc: float = 0.08      # [m^2] x/y covariance trace below which recovery ends
    min_match: float = 0.4    # localizer match score needed to trust a fix / end recovery (0.5 is met
                              # only 53-70 % of the time in well-localized 150-pedestrian runs: docs/lost_roc)
    enter_hold: float = 0.5   # [s] an enter condition must hold this long
    leave_hold: float = 1.0   # [s] the leave condition must hold this long
    veto_ratio: float = 1.25  # a deviation alarm is vetoed when the scan fits the localizer's pose this many
                              # times better than the odometry prediction (0: never, as the paper; >= 1)
    jump_step: float = 0.5    # [m] ... and the localizer never moved this far against the prediction in one
                              # update since the last fix (a jump, not a drift, is never vetoed)

    def validate(self) -> None:
        for name in ("eta", "eta_c", "eta_rc"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"mode switcher: {name} must be positive, got {v!r}")
        if not self.eta_rc < self.eta_c:
            raise ValueError(f"mode switcher: eta_rc ({self.eta_rc}) must be below eta_c ({self.eta_c})")
        if not (0 <= self.min_match <= 1 and self.enter_hold >= 0 and self.leave_hold >= 0):
            raise ValueError("mode switcher: min_match must be in [0, 1] and the holds >= 0")
        v = self.veto_ratio
        if not (isinstance(v, (int, float)) and math.isfinite(v) and (v == 0 or v >= 1)):
            raise ValueError(f"mode switcher: veto_ratio must be 0 (off) or >= 1, got {v!r}")
        if not (isinstance(self.jump_step, (int, float)) and math.isfinite(self.jump_step) and self.jump_step > 0):
            raise ValueError(f"mode switcher: jump_step must be positive, got {self.jump_step!r}")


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
        self._pending: Optional[_Pending] = None
        self.vetoes = 0  # deviation alarms vetoed (see the module doc)
        self.veto_reason = ""  # what the last veto vetoed (the mode and .reason stay as they were)
        self.alarm_fits: List[AlarmFit] = []  # every deviation alarm the scorer judged, vetoed or not
        self.max_step = 0.0  # [m] the largest change of (localizer - prediction) between updates since the fix
        self._offset: Optional[Tuple[float, float]] = None  # (localizer - prediction) at the last update

    def trust(self, pose: Pose, odom: Pose) -> None:
        """An externally given fix (initial pose, a user's pose estimate) at odometry pose
        `odom` becomes the anchor of the odometry prediction."""
        vals = (*pose, *odom)
        if len(pose) != 3 or len(odom) != 3 or not all(math.isfinite(v) for v in vals):
            raise ValueError(f"mode switcher: trusted fix needs finite (x, y, yaw) poses, got {pose}, {odom}")
        self._set_anchor(tuple(pose), tuple(odom))
        self._enter_since = self._pending = None  # a hold judged against the old anchor is void

    @property
    def last_veto(self) -> Optional[Tuple[float, float]]:
        """(likelihood near the localizer, near the prediction) of the last alarm judged."""
        return None if not self.alarm_fits else (self.alarm_fits[-1].at_pose, self.alarm_fits[-1].at_predicted)

    def _set_anchor(self, pose: Pose, odom: Pose) -> None:
        self.anchor = (pose, odom)
        self.max_step, self._offset = 0.0, (0.0, 0.0)

    def predicted(self, odom: Pose) -> Optional[Pose]:
        """The pose odometry predicts from the last trusted fix (None before the first)."""
        if self.anchor is None:
            return None
        fix, odom_fix = self.anchor
        return compose(fix, compose(inverse(odom_fix), odom))

    def update(self, t: float, odom: Pose, pose: Pose, cov_xx: float, cov_yy: float, match: float = 1.0,
               score: Optional[Scorer] = None) -> bool:
        """Feeds one localizer update; returns True when the mode changed (see .mode, .reason).
        score: the scan likelihood of poses (for the veto; None: no veto)."""
        vals = (t, *odom, *pose, cov_xx, cov_yy, match)
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"mode switcher: non-finite input {vals}")
        s = self.s
        self.covariance = max(cov_xx, 0.0) + max(cov_yy, 0.0)
        pred = self.predicted(odom)
        self.deviation = math.hypot(pose[0] - pred[0], pose[1] - pred[1]) if pred is not None else 0.0
        if pred is not None:
            off = (pose[0] - pred[0], pose[1] - pred[1])
            if self._offset is not None:
                self.max_step = max(self.max_step, math.hypot(off[0] - self._offset[0], off[1] - self._offset[1]))
            self._offset = off
        if self.mode == self.NORMAL:
            why = []
            if self.deviation > s.eta:
                why.append(f"localizer is {self.deviation:.2f} m from the odometry prediction (> {s.eta})")
            if self.covariance > s.eta_c:
                why.append(f"covariance {self.covariance:.3f} m^2 (> {s.eta_c})")
            if why:
                self._enter_since = t if self._enter_since is None else self._enter_since
                self._pending = _Pending("; ".join(why), pred, pose, self.deviation > s.eta, odom,
                                         self.covariance > s.eta_c)
                if t - self._enter_since >= s.enter_hold - 1e-9:
                    return self._enter(t, pred, score)
            else:
                self._enter_since = self._pending = None
                if self.covariance < s.eta_rc and match >= s.min_match:
                    self._set_anchor(pose, odom)
            return False
        # recovery
        if self.covariance < s.eta_rc and match >= s.min_match:
            self._leave_since = t if self._leave_since is None else self._leave_since
            if t - self._leave_since >= s.leave_hold - 1e-9:
                self.mode = self.NORMAL
                self.reason = f"re-localized: covariance {self.covariance:.3f} m^2 (< {s.eta_rc}), match {match:.2f}"
                self._set_anchor(pose, odom)
                self.restart_pose = None
                self._leave_since = None
                return True
        else:
            self._leave_since = None
        return False

    def tick(self, t: float, odom: Optional[Pose] = None, score: Optional[Scorer] = None) -> bool:
        """Judges the enter hold on the clock between localizer updates: the last update's
        estimate stands until the next one, so when its enter condition has held for
        enter_hold seconds by time t the switcher enters recovery now, even if the filter has
        not updated since (it updates on motion only, and a robot that froze right after a
        jump never moves to trigger one). `odom` (now) refreshes the restart pose's odometry
        prediction. Leaving recovery still needs updates. score: as update's. Returns True when
        the mode changed."""
        if not math.isfinite(t) or (odom is not None and (len(odom) != 3 or not all(math.isfinite(v) for v in odom))):
            raise ValueError(f"mode switcher: non-finite tick input t={t!r}, odom={odom!r}")
        if self.mode != self.NORMAL or self._enter_since is None or self._pending is None:
            return False
        if t - self._enter_since < self.s.enter_hold - 1e-9:
            return False
        pred = self.predicted(odom) if odom is not None else self._pending.predicted
        return self._enter(t, pred, score, odom)

    def _vetoed(self, pred: Pose, pose: Pose, t: float, score: Scorer) -> bool:
        """True when the scan fits the localizer's `pose` veto_ratio times better than the
        odometry prediction `pred` (each searched over VETO_SEARCH). Every deviation alarm
        scored goes to alarm_fits, with the veto off too."""
        if not (self._pending.jumped and not self._pending.uncertain and pred is not None):
            return False
        near = np.concatenate([np.asarray(pose, float)[None, :] + VETO_SEARCH,
                               np.asarray(pred, float)[None, :] + VETO_SEARCH])
        values = np.asarray(score(near), dtype=float).reshape(-1)
        if values.shape != (len(near),) or not np.all(np.isfinite(values)):
            raise ValueError(f"mode switcher: the scorer must give {len(near)} finite likelihoods, got {values.shape}")
        at_pose, at_pred = float(values[:len(VETO_SEARCH)].max()), float(values[len(VETO_SEARCH):].max())
        vetoed = self.s.veto_ratio > 0 and at_pose >= self.s.veto_ratio * at_pred and self.max_step < self.s.jump_step
        self.alarm_fits.append(AlarmFit(t, tuple(pose), tuple(pred), at_pose, at_pred, self.max_step, vetoed))
        return vetoed

    def _enter(self, t: float, pred: Optional[Pose], score: Optional[Scorer] = None,
               odom_now: Optional[Pose] = None) -> bool:
        reason, pose, jumped, odom = self._pending.reason, self._pending.pose, self._pending.jumped, self._pending.odom
        if odom_now is not None:  # a tick: the last update's estimate, moved by the odometry since
            pose, odom = compose(pose, compose(inverse(odom), odom_now)), tuple(odom_now)
        if score is not None and self._vetoed(pred, pose, t, score):
            # a drift alarm: the localizer is right, the odometry prediction is not
            self._set_anchor(tuple(pose), tuple(odom))
            self.vetoes += 1
            self.veto_reason = (f"{reason}: vetoed, the scan fits the localizer {self.last_veto[0]:.1f} against "
                                f"{self.last_veto[1]:.1f} at the prediction")
            self._enter_since = self._pending = None
            return False
        self.mode, self.reason = self.RECOVERY, reason
        self.restart_pose = (pred if pred is not None else pose) if jumped else None
        self._enter_since = self._leave_since = self._pending = None
        return True
