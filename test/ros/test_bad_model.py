#!/usr/bin/env python3
"""rostest: a missing or corrupt model file, or a torch checkpoint instead of its safetensors
export, makes local_planner log a fatal error naming the file, and the node exits."""

import sys
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from rosgraph_msgs.msg import Log


class BadModelTest(unittest.TestCase):
    def test_errors_name_the_file_and_the_nodes_exit(self):
        lock = threading.Lock()
        fatal = {}

        seen = set()

        def on_log(msg):
            seen.add((msg.name, msg.level))
            if msg.level >= Log.ERROR and msg.name in ("/planner_missing", "/planner_corrupt", "/planner_torch"):
                with lock:
                    fatal.setdefault(msg.name, msg.msg)

        rospy.Subscriber("/rosout", Log, on_log, queue_size=50)
        end = time.monotonic() + 60
        while time.monotonic() < end and len(fatal) < 3:
            time.sleep(0.2)
        self.assertIn("/nonexistent/rl2_model.pt", fatal.get("/planner_missing", ""), (fatal, seen))
        self.assertIn("gradient.pgm", fatal.get("/planner_corrupt", ""), fatal)
        self.assertIn("python -m rl2.learn.policy --export", fatal.get("/planner_torch", ""), fatal)
        self.assertIn("model.pt", fatal.get("/planner_torch", ""), fatal)
        time.sleep(2.0)
        alive = set(rosnode.get_node_names()) & {"/planner_missing", "/planner_corrupt", "/planner_torch"}
        self.assertEqual(alive, set(), "nodes still running after a fatal model error")


if __name__ == "__main__":
    rospy.init_node("test_bad_model")
    rostest.rosrun("rl2", "bad_model", BadModelTest, sys.argv)
