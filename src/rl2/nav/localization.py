"""ROS-free helpers around the C++ particle filter: settings from the amcl-named YAML
(config/localizer.yaml), and a tracker that feeds it the World's odometry and scans."""

from __future__ import annotations

import math
import os
from typing import Optional

import numpy as np
import yaml

from rl2 import _core

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "config", "localizer.yaml")

# the node's own parameters (frames, tf, scan limits, initial pose), not the filter's
_ROS_ONLY = {"transform_tolerance", "global_frame_id", "odom_frame_id", "base_frame_id", "tf_broadcast",
             "laser_max_range", "laser_min_range", "initial_pose_x", "initial_pose_y", "initial_pose_a",
             "initial_cov_xx", "initial_cov_yy", "initial_cov_aa", "use_initial_pose", "save_pose_rate", "session"}


def settings_from_dict(d: dict, source: str = "<dict>") -> "_core.ParticleFilterSettings":
    """amcl-named parameters -> the filter's settings, by the map the Localizer nodelet reads
    them with (rl2/localizer_params.h); unknown names and bad values are refused naming `source`."""
    unknown = sorted(set(d) - _ROS_ONLY - set(_core.LOCALIZER_PARAM_NAMES))
    if unknown:
        raise ValueError(f"{source}: unknown localizer parameter '{unknown[0]}'")
    try:
        return _core.localizer_params({k: v for k, v in d.items() if k not in _ROS_ONLY})
    except ValueError as e:
        raise ValueError(f"{source}: localizer {e}") from None


def load_settings(path: str = CONFIG, overrides: Optional[dict] = None) -> "_core.ParticleFilterSettings":
    """The settings of a localizer YAML (amcl names), with `overrides` (same names) on top."""
    with open(path) as f:
        d = yaml.safe_load(f) or {}
    return settings_from_dict({**d, **(overrides or {})}, path + (f" + {overrides}" if overrides else ""))


class Tracker:
    """Runs a ParticleFilter on one robot of a World (odometry + scans), as the ROS
    localizer does on /odom tf and /scan."""

    def __init__(self, world, robot: int = 0, settings: Optional["_core.ParticleFilterSettings"] = None,
                 initial_cov=(0.1, 0.1, 0.05)):
        self.world, self.robot = world, robot
        lidar = world.settings.lidar
        self.scan_args = dict(angle_min=lidar.angle_min, angle_increment=lidar.angle_increment,
                              range_min=lidar.range_min, range_max=lidar.range_max)
        self.pf = _core.ParticleFilter(world.scenario.grid, settings or load_settings())
        self.pf.set_pose(world.true_poses[robot], np.diag(initial_cov))

    def update(self) -> bool:
        w = self.world
        return self.pf.update(w.odom_poses[self.robot], w.scans[self.robot], **self.scan_args)

    def error(self) -> float:
        m, t = self.pf.mean, self.world.true_poses[self.robot]
        return math.hypot(m[0] - t[0], m[1] - t[1])
