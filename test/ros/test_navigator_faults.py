#!/usr/bin/env python3
"""rostest: the DWA navigator stops within 0.2 s once scans are 0.5 s stale, stops on empty
and all-NaN scans, and drives on when good scans return."""

import sys
import threading
import unittest

import actionlib
import rospy
import rostest
from geometry_msgs.msg import Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from wait_util import ScanRelay


class NavigatorFaultsTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.cmds = []
        cls.scan_relay = ScanRelay()
        rospy.Subscriber("/cmd_vel", Twist, cls.on_cmd, queue_size=50)
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(60)), "no move_base action server"

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.cmds.append((rospy.get_time(), msg.linear.x, msg.angular.z))

    def window(self, seconds):
        with self.lock:
            self.cmds.clear()
        rospy.sleep(seconds)
        with self.lock:
            return list(self.cmds)

    def test_faults(self):
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = 40.0, 6.0
        goal.target_pose.pose.orientation.w = 1.0
        self.client.send_goal(goal)
        self.assertTrue(any(v > 0.05 for _, v, _ in self.window(3.0)), "not driving with good scans")
        # stale scans
        self.scan_relay.mode = "off"
        cmds = self.window(1.5)
        last = self.scan_relay.last_relayed
        stops = [t for t, v, w in cmds if v == 0.0 and w == 0.0 and t > last + 0.5 - 1e-6]
        self.assertTrue(stops, f"no zero command after the scans stopped: {cmds[-3:]}")
        self.assertLessEqual(stops[0] - last, 0.5 + 0.2, f"stopped {stops[0] - last:.2f} s after the last scan")
        self.assertEqual([c for c in cmds if c[0] > stops[0] and (c[1] != 0.0 or c[2] != 0.0)], [])
        for bad in ("empty", "nan"):
            self.scan_relay.mode = "on"
            self.assertTrue(any(v > 0.05 for _, v, _ in self.window(2.0)), f"not driving again before {bad}")
            self.scan_relay.mode = bad
            rospy.sleep(0.3)
            cmds = self.window(1.0)
            self.assertTrue(cmds and all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"{bad} scans: {cmds[:3]}")
        self.scan_relay.mode = "on"
        self.assertTrue(any(v > 0.05 for _, v, _ in self.window(2.0)), "not driving after the faults")
        self.client.cancel_goal()


if __name__ == "__main__":
    rospy.init_node("test_navigator_faults")
    rostest.rosrun("rl2", "navigator_faults", NavigatorFaultsTest, sys.argv)
