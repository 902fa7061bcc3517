"""ROS-free helpers around the C++ particle filter: settings from the amcl-named YAML
(config/localizer.yaml), and a tracker that feeds it the World's odometry and scans."""

from __future__ import annotations

import math
import os
from typing import Optional

import numpy as np
import yaml

from rl2 import _core

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "localizer.yaml")

def _bool(value) -> bool:
    if isinstance(value, bool):
        return value
    raise ValueError(f"expected true or false, got {value!r}")


# amcl parameter name -> (settings path, type)
_FIELDS = {
    "min_particles": ("min_particles", int), "max_particles": ("max_particles", int),
    "kld_err": ("kld_err", float), "kld_z": ("kld_z", float),
    "update_min_d": ("update_min_d", float), "update_min_a": ("update_min_a", float),
    "resample_interval": ("resample_interval", int),
    "recovery_alpha_slow": ("recovery_alpha_slow", float), "recovery_alpha_fast": ("recovery_alpha_fast", float),
    "recovery_per_beam": ("recovery_per_beam", _bool),
    "odom_alpha1": ("odom.alpha1", float), "odom_alpha2": ("odom.alpha2", float),
    "odom_alpha3": ("odom.alpha3", float), "odom_alpha4": ("odom.alpha4", float),
    "laser_z_hit": ("laser.z_hit", float), "laser_z_rand": ("laser.z_rand", float),
    "laser_sigma_hit": ("laser.sigma_hit", float), "laser_likelihood_max_dist": ("laser.likelihood_max_dist", float),
    "laser_max_beams": ("laser_max_beams", int), "match_distance": ("match_distance", float),
    "global_candidates": ("global_candidates", int), "initial_pose_snap": ("initial_pose_snap", float),
    "seed": ("seed", int),
    "do_beamskip": ("do_beamskip", _bool), "beam_skip_distance": ("beam_skip_distance", float),
    "beam_skip_threshold": ("beam_skip_threshold", float),
    "beam_skip_error_threshold": ("beam_skip_error_threshold", float),
}
_ROS_ONLY = {"transform_tolerance", "global_frame_id", "odom_frame_id", "base_frame_id", "tf_broadcast",
             "laser_max_range", "laser_min_range", "initial_pose_x", "initial_pose_y", "initial_pose_a",
             "initial_cov_xx", "initial_cov_yy", "initial_cov_aa", "use_initial_pose", "save_pose_rate", "session"}


def settings_from_dict(d: dict, source: str = "<dict>") -> "_core.ParticleFilterSettings":
    s = _core.ParticleFilterSettings()
    for key, value in d.items():
        if key in _ROS_ONLY:
            continue
        if key not in _FIELDS:
            raise ValueError(f"{source}: unknown localizer parameter '{key}'")
        path, typ = _FIELDS[key]
        try:
            value = typ(value)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{source}: localizer parameter '{key}': {e}") from None
        if "." in path:
            group, field = path.split(".")
            sub = getattr(s, group)
            setattr(sub, field, value)
            setattr(s, group, sub)
        else:
            setattr(s, path, value)
    s.validate()
    return s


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
