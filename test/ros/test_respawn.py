#!/usr/bin/env python3
"""rostest: killing the localizer and the local planner mid-goal; both are respawned by
the launch file and navigation resumes to the goal."""

import math
import sys
import threading
import time
import unittest

import actionlib
import rosnode
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseWithCovarianceStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry

from wait_util import wait_until


class RespawnTest(unittest.TestCase):
    def test_killed_nodes_come_back_and_the_goal_succeeds(self):
        lock = threading.Lock()
        state = {"truth": None, "poses": []}

        def on_truth(msg):
            state["truth"] = (msg.pose.pose.position.x, msg.pose.pose.position.y)

        def on_pose(msg):
            with lock:
                state["poses"].append((time.monotonic(), msg.pose.pose.position.x, msg.pose.pose.position.y))

        rospy.Subscriber("/ground_truth/odom", Odometry, on_truth, queue_size=1)
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, on_pose, queue_size=10)
        client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)), "no move_base action server")
        wait_until(lambda: state["truth"] is not None and state["poses"], 60, "ground truth and amcl_pose")
        gx, gy = 40.0, 6.0
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = gx, gy
        goal.target_pose.pose.orientation.w = 1.0
        client.send_goal(goal)
        rospy.sleep(5.0)
        killed_at = time.monotonic()
        self.assertEqual(rosnode.kill_nodes(["/localizer"])[1], [], "could not kill /localizer")
        rospy.sleep(6.0)
        self.assertEqual(rosnode.kill_nodes(["/local_planner"])[1], [], "could not kill /local_planner")
        # the localizer is back: poses again, near the truth
        wait_until(lambda: any(t > killed_at + 1.0 for t, _, _ in state["poses"]), 60, "amcl_pose after respawn")
        self.assertTrue(client.wait_for_result(rospy.Duration(200)), "goal did not finish")
        self.assertEqual(client.get_state(), GoalStatus.SUCCEEDED, client.get_goal_status_text())
        x, y = state["truth"]
        self.assertLess(math.hypot(x - gx, y - gy), 0.8)
        nodes = set(rosnode.get_node_names())
        self.assertTrue({"/localizer", "/local_planner"} <= nodes, nodes)
        with lock:
            t, px, py = state["poses"][-1]
        self.assertLess(math.hypot(px - x, py - y), 0.5, "respawned localizer is off the truth")


if __name__ == "__main__":
    rospy.init_node("test_respawn")
    rostest.rosrun("rl2", "respawn", RespawnTest, sys.argv)
