"""What the RL planner sees and commands, in numpy (no torch): the network's input/output
configuration, scan preprocessing and goals in the robot frame. Shared by the training
environment, the evaluation and the ROS node."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rl2 import _core


@dataclass
class PolicyConfig:
    beams: int = 360           # lidar beams per scan
    frames: int = 3            # stacked scans
    frame_stride: int = 1      # they are scans t, t-s, ..., t-(frames-1)s (1: consecutive, Long et al.)
    max_range: float = 6.0     # [m] readings are clipped here (REP 117 +inf -> max_range)
    v_max: float = 1.0         # [m/s] actor's forward speed limit
    w_max: float = 1.0         # [rad/s] actor's turn-rate limit
    goal_scale: float = 3.0    # [m] goal coordinates are divided by this (sub-goals are ~3 m ahead)
    goal_clip: float = 3.0     # after scaling, coordinates are clipped to [-goal_clip, goal_clip]
    init_log_std: float = -0.5  # initial log-std of both action dimensions

    def __post_init__(self):
        for name in ("beams", "frames", "frame_stride"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"PolicyConfig.{name} must be >= 1, got {getattr(self, name)}")
        for name in ("max_range", "v_max", "w_max", "goal_scale", "goal_clip"):
            if not float(getattr(self, name)) > 0.0:
                raise ValueError(f"PolicyConfig.{name} must be > 0, got {getattr(self, name)}")

    @property
    def history(self) -> int:
        """Scans a planner keeps to stack frames t, t-s, ..., t-(frames-1)s."""
        return (self.frames - 1) * self.frame_stride + 1


def preprocess_scans(scans: np.ndarray, max_range: float) -> np.ndarray:
    """[..., beams] raw readings -> [0, 1] float32 (+inf / NaN / > max -> 1, -inf -> 0: too
    close reads as touching). The C++ rl2::normalizeScan, the one the run-time planner uses."""
    return _core.normalize_scans(scans, max_range)


def goal_in_robot_frame(pose: np.ndarray, goal_xy: np.ndarray) -> np.ndarray:
    """[N, 3] poses and [N, 2] world goals -> [N, 2] goals in the robot frame [m]."""
    pose = np.atleast_2d(pose)
    goal_xy = np.atleast_2d(goal_xy)
    dx, dy = goal_xy[:, 0] - pose[:, 0], goal_xy[:, 1] - pose[:, 1]
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)


def scan_problem(scan: np.ndarray, angle_min: float, angle_increment: float) -> str:
    """Why a scan is unusable ('' if it is fine): no readings, bad angles, or more than half
    of them NaN (REP 117 invalid; +Inf = nothing in range is fine). The C++ core's check
    (rl2/scan_input.h), the one the RL planner applies."""
    return _core.scan_problem(np.asarray(scan, dtype=np.float32).ravel(), float(angle_min), float(angle_increment))
