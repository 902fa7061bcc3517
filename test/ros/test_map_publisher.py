#!/usr/bin/env python3
"""rostest: the map publisher's /map, /map_metadata and static_map against the reference."""

import math
import os
import subprocess
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import roslib.packages
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from map_reference import expected_grid  # noqa: E402


def wait_for_message(topic, cls, timeout):
    """Subscribes and waits for one message (works for latched topics)."""
    got = []
    ev = threading.Event()

    def cb(msg):
        got.append(msg)
        ev.set()

    sub = rospy.Subscriber(topic, cls, cb)
    ev.wait(timeout)
    sub.unregister()
    return got[0] if got else None


def yaw_of(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class MapPublisherTest(unittest.TestCase):
    def check_info(self, info, meta, cells):
        self.assertAlmostEqual(info.resolution, meta["resolution"], places=6)
        self.assertEqual(info.width, cells.shape[1])
        self.assertEqual(info.height, cells.shape[0])
        self.assertAlmostEqual(info.origin.position.x, meta["origin"][0], places=6)
        self.assertAlmostEqual(info.origin.position.y, meta["origin"][1], places=6)
        self.assertAlmostEqual(yaw_of(info.origin.orientation), meta["origin"][2], places=6)

    def test_maps_match_reference(self):
        cases = rospy.get_param("~cases")
        self.assertEqual(len(cases), 3)
        for case in cases:
            prefix = "/" + case["ns"] + "/" if case["ns"] else "/"
            meta, cells = expected_grid(case["yaml"])
            with self.subTest(ns=case["ns"]):
                msg = wait_for_message(prefix + "map", OccupancyGrid, 30.0)
                self.assertIsNotNone(msg, f"no message on {prefix}map")
                self.assertEqual(msg.header.frame_id, case["frame"])
                self.check_info(msg.info, meta, cells)
                got = np.array(msg.data, dtype=np.int8).reshape(msg.info.height, msg.info.width)
                mismatch = np.argwhere(got != cells)
                self.assertEqual(len(mismatch), 0, f"{len(mismatch)} cells differ, first at {mismatch[:3]}")
                # The graded maps hold every grey level: all three values must occur.
                if case["ns"]:
                    self.assertEqual(set(np.unique(got)), {-1, 0, 100})
                md = wait_for_message(prefix + "map_metadata", MapMetaData, 10.0)
                self.assertIsNotNone(md)
                self.check_info(md, meta, cells)
                rospy.wait_for_service(prefix + "static_map", 10.0)
                resp = rospy.ServiceProxy(prefix + "static_map", GetMap)()
                self.assertEqual(tuple(resp.map.data), tuple(msg.data))

    def test_standalone_node_rejects_bad_map(self):
        exe = roslib.packages.find_node("rl2", "map_server")
        self.assertTrue(exe, "map_server executable not found")
        bad = "/nonexistent/rl2_no_such_map.yaml"
        proc = subprocess.run([exe[0], bad, "__name:=bad_map_server"], capture_output=True, text=True, timeout=60)
        self.assertEqual(proc.returncode, 1, proc.stdout + proc.stderr)
        out = proc.stdout + proc.stderr
        self.assertIn(bad, out)
        self.assertIn("no such file", out)


if __name__ == "__main__":
    rospy.init_node("test_map_publisher")
    rostest.rosrun("rl2", "test_map_publisher", MapPublisherTest, sys.argv)
