"""nav_msgs/OccupancyGrid and geometry_msgs/Quaternion to the core's types, ROS-free: the
messages are read by their fields only, so the nodes share one conversion and tests can
pass plain objects."""

from __future__ import annotations

import math

import numpy as np

from rl2 import _core


def yaw_of(q) -> float:
    """Yaw [rad] of a quaternion (x, y, z, w fields)."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def grid_from_message(msg) -> "_core.OccupancyGrid":
    """The core's grid of an OccupancyGrid message (cells, resolution, origin with its yaw).
    Raises ValueError for data that does not fill width x height or a bad resolution."""
    info = msg.info
    data = np.asarray(msg.data, dtype=np.int8)
    if data.size != info.width * info.height:
        raise ValueError(f"map: {data.size} cells for {info.width} x {info.height}")
    o = info.origin
    return _core.OccupancyGrid(data.reshape(info.height, info.width), info.resolution,
                               (o.position.x, o.position.y, yaw_of(o.orientation)))
