#!/usr/bin/env python3
"""rostest: the localizer fed from a recorded bag (scan, odom, tf, the start on
/initialpose) reproduces the recorded run's poses and stays near the recorded truth."""

import math
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry


class ReplayTest(unittest.TestCase):
    def test_replay_reproduces_poses(self):
        lock = threading.Lock()
        got, recorded, truth = [], [], []

        def add(lst):
            def cb(msg):
                p = msg.pose.pose.position
                with lock:
                    lst.append((msg.header.stamp.to_sec(), p.x, p.y))
            return cb

        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, add(got), queue_size=50)
        rospy.Subscriber("/recorded/amcl_pose", PoseWithCovarianceStamped, add(recorded), queue_size=50)
        rospy.Subscriber("/ground_truth/odom", Odometry, add(truth), queue_size=100)
        end = time.monotonic() + 90
        # the bag lasts 33 s (played at its own rate after a 3 s delay); done when the
        # recorded poses have stopped coming for 3 s of wall time
        last_n, last_change = -1, time.monotonic()
        while time.monotonic() < end and not rospy.is_shutdown():
            with lock:
                n = len(recorded)
            if n != last_n:
                last_n, last_change = n, time.monotonic()
            elif n > 100 and time.monotonic() - last_change > 3.0:
                break
            time.sleep(0.2)
        with lock:
            g, r, tr = np.array(got), np.array(recorded), np.array(truth)
        self.assertGreater(len(r), 100, "the bag did not play")
        self.assertGreater(len(g), 0.7 * len(r), f"replayed localizer published {len(g)} poses vs {len(r)} recorded")
        # compare at the recorded stamps (nearest replayed pose within 0.25 s)
        d_rec, d_truth = [], []
        for t, x, y in r:
            k = int(np.argmin(np.abs(g[:, 0] - t)))
            if abs(g[k, 0] - t) <= 0.25:
                d_rec.append(math.hypot(g[k, 1] - x, g[k, 2] - y))
                j = int(np.argmin(np.abs(tr[:, 0] - g[k, 0])))
                d_truth.append(math.hypot(g[k, 1] - tr[j, 1], g[k, 2] - tr[j, 2]))
        self.assertGreater(len(d_rec), 0.7 * len(r), "too few replayed poses at the recorded stamps")
        med, p95 = np.median(d_rec), np.percentile(d_rec, 95)
        rospy.loginfo("replay vs recorded: median %.3f m, p95 %.3f m; vs truth median %.3f m over %d poses",
                      med, p95, np.median(d_truth), len(d_rec))
        self.assertLess(med, 0.15, f"median {med:.3f} m from the recorded poses")
        self.assertLess(p95, 0.5, f"p95 {p95:.3f} m from the recorded poses")
        self.assertLess(np.median(d_truth), 0.3)


if __name__ == "__main__":
    rospy.init_node("test_localizer_replay")
    rostest.rosrun("rl2", "localizer_replay", ReplayTest, sys.argv)
