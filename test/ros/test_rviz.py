#!/usr/bin/env python3
"""rostest: rviz (nav.rviz) under the test's X display shows the expected displays while
the robot drives a goal; the screenshot is checked by rl2.eval.rviz_check (blank view or a
missing display fails)."""

import os
import sys
import tempfile
import unittest

import actionlib
import rospy
import rostest
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal

from rl2.eval.rviz_check import analyse, check, load


class RvizTest(unittest.TestCase):
    def test_screenshot_shows_the_displays(self):
        self.assertTrue(os.environ.get("DISPLAY"), "no X display (run under Xvfb: setup.sh test starts one)")
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)), "no move_base action server")
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = 6.1, 28.0
        goal.target_pose.pose.orientation.w = 1.0
        client.send_goal(goal)
        rospy.sleep(8.0)  # a plan, scans and pedestrians on screen
        from PIL import ImageGrab
        path = os.path.join(tempfile.gettempdir(), "rl2_rviz_test.png")
        problems = None
        for _ in range(5):  # rviz may still be starting on a slow machine
            ImageGrab.grab(xdisplay=os.environ["DISPLAY"]).save(path)
            problems = check(load(path))
            if not problems:
                break
            rospy.sleep(5.0)
        client.cancel_goal()
        self.assertEqual(problems, [], f"{path}: {analyse(load(path))}")


if __name__ == "__main__":
    rospy.init_node("test_rviz")
    rostest.rosrun("rl2", "rviz_screenshot", RvizTest, sys.argv)
