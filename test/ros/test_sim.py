#!/usr/bin/env python3
"""rostest: crowd_sim + ScanSimulator wiring, rates and the cmd_vel watchdog; the simulator's
pause / resume and withhold services."""

import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_srvs.srv import Empty, SetBool
from tf2_msgs.msg import TFMessage

from rl2 import _core
from rl2.msg import PedestrianArray
from rl2.sim import crowd_variants


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wait_util import wait_until  # noqa: E402

class Recorder:
    def __init__(self, topic, cls):
        self.msgs = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, cls, self.cb, queue_size=100)

    def cb(self, m):
        with self.lock:
            self.msgs.append(m)

    def last(self):
        with self.lock:
            return self.msgs[-1] if self.msgs else None

    def since(self, t):
        with self.lock:
            return [m for m in self.msgs if m.header.stamp.to_sec() >= t]


def sim_sleep(seconds):
    """Sleep in simulation time (rospy.sleep follows /clock)."""
    rospy.sleep(rospy.Duration.from_sec(seconds))


class SimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scans = Recorder("/scan", LaserScan)
        cls.truth = Recorder("/ground_truth/odom", Odometry)
        cls.odom = Recorder("/odom", Odometry)
        cls.peds = Recorder("/pedestrians", PedestrianArray)
        cls.clock = []
        rospy.Subscriber("/clock", Clock, lambda m: cls.clock.append(m.clock.to_sec()), queue_size=100)
        cls.odom_tf = []  # stamps of odom -> base_footprint on /tf
        rospy.Subscriber("/tf", TFMessage, lambda m: cls.odom_tf.extend(
            t.header.stamp.to_sec() for t in m.transforms if t.child_frame_id == "base_footprint"), queue_size=100)
        cls.cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=10)
        wait_until(lambda: cls.scans.last() is not None and cls.truth.last() is not None, 60.0, "first scan")

    def drive(self, v, w, sim_seconds):
        """Publishes (v, w) every 0.1 s of simulation time for sim_seconds."""
        end = rospy.get_time() + sim_seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            t = Twist()
            t.linear.x, t.angular.z = v, w
            self.cmd.publish(t)
            sim_sleep(0.1)

    def test_1_clock_and_scans(self):
        # the clock subscription may connect after the first scan arrived: give it a moment
        wait_until(lambda: len(self.clock) > 5, 5.0, "clock messages")
        self.assertGreater(len(self.clock), 5)
        self.assertTrue(all(b > a for a, b in zip(self.clock, self.clock[1:])), "clock must advance")
        t0 = rospy.get_time()
        sim_sleep(3.0)
        scans = self.scans.since(t0 + 0.5)
        scans = [s for s in scans if s.header.stamp.to_sec() <= t0 + 2.5]
        # 2 s of simulation time at 10 Hz.
        self.assertGreaterEqual(len(scans), 18, len(scans))
        self.assertLessEqual(len(scans), 22, len(scans))
        stamps = [s.header.stamp.to_sec() for s in scans]
        for a, b in zip(stamps, stamps[1:]):
            self.assertAlmostEqual(b - a, 0.1, delta=0.011)
        s = scans[-1]
        self.assertEqual(len(s.ranges), 360)
        self.assertEqual(s.header.frame_id, "base_scan")
        self.assertAlmostEqual(s.angle_increment, 2 * math.pi / 360, places=5)
        self.assertAlmostEqual(s.range_max, 6.0, places=5)
        finite = [r for r in s.ranges if math.isfinite(r)]
        self.assertGreater(len(finite), 100, "a corridor scan sees walls")
        self.assertTrue(all(s.range_min <= r <= s.range_max for r in finite))
        self.assertTrue(all(r == math.inf or math.isfinite(r) or r == -math.inf for r in s.ranges))
        self.assertEqual(len(self.peds.last().pedestrians), 20)
        # the crowd variant the simulator runs (seed 0, the corridor's own settings)
        crowd = rospy.get_param("~crowd", "default")
        expected = crowd_variants.describe(crowd_variants.draw(crowd, _core.WorldSettings(), 0))
        self.assertEqual(rospy.get_param("/crowd_sim/crowd_params"), expected, f"crowd {crowd}")

    def test_2_moves_and_watchdog_stops(self):
        start = self.truth.last().pose.pose.position
        self.drive(0.4, 0.0, 2.0)
        moved = self.truth.last()
        dist = math.hypot(moved.pose.pose.position.x - start.x, moved.pose.pose.position.y - start.y)
        self.assertGreater(dist, 0.4, "robot must move on /cmd_vel")
        self.assertGreater(moved.twist.twist.linear.x, 0.2)
        # No more commands: the watchdog (0.5 s) stops the robot; deceleration takes <= 0.4 s.
        sim_sleep(1.2)
        stopped = self.truth.last()
        self.assertAlmostEqual(stopped.twist.twist.linear.x, 0.0, places=6)
        p1 = stopped.pose.pose.position
        sim_sleep(0.5)
        p2 = self.truth.last().pose.pose.position
        self.assertLess(math.hypot(p2.x - p1.x, p2.y - p1.y), 1e-6)
        # Odometry moved too (and is a different, noisy estimate).
        self.assertGreater(abs(self.odom.last().pose.pose.position.x - start.x), 0.3)

    def test_3_nan_command_stops(self):
        self.drive(0.4, 0.0, 1.0)
        self.assertGreater(self.truth.last().twist.twist.linear.x, 0.2)
        bad = Twist()
        bad.linear.x = float("nan")
        for _ in range(10):
            self.cmd.publish(bad)
            sim_sleep(0.1)
        self.assertAlmostEqual(self.truth.last().twist.twist.linear.x, 0.0, places=6)
        self.assertTrue(all(math.isfinite(v) for v in (self.truth.last().pose.pose.position.x,
                                                       self.truth.last().pose.pose.position.y)))

    def test_4_pause_stops_the_clock_and_every_publication(self):
        for name in ("/crowd_sim/pause", "/crowd_sim/resume"):
            rospy.wait_for_service(name, 10.0)
        pause = rospy.ServiceProxy("/crowd_sim/pause", Empty)
        resume = rospy.ServiceProxy("/crowd_sim/resume", Empty)
        pause()  # answers once the loop stands
        time.sleep(0.3)  # what was on its way arrives
        clocks, scans, truths = len(self.clock), len(self.scans.msgs), len(self.truth.msgs)
        paused_at = self.clock[-1]
        time.sleep(2.0)  # wall time: 6 s of simulation at this launch's real-time factor 3
        try:
            self.assertEqual(len(self.clock), clocks, "/clock went on while paused")
            self.assertEqual(len(self.truth.msgs), truths, "ground truth went on while paused")
            self.assertEqual(len(self.scans.msgs), scans, "/scan went on while paused")
            self.assertEqual(rospy.get_time(), paused_at)
        finally:
            resume()
        wait_until(lambda: len(self.clock) > clocks + 10, 10.0, "/clock after resume")
        self.assertGreater(self.clock[-1], paused_at)
        self.assertAlmostEqual(self.clock[clocks] - paused_at, 0.1, delta=1e-6, msg="the clock resumes where it stood")
        wait_until(lambda: self.scans.last().header.stamp.to_sec() > paused_at, 10.0, "/scan after resume")

    def test_5_withheld_scans_and_tf_stop_while_the_clock_goes_on(self):
        for what, stamps in (("scans", lambda: [s.header.stamp.to_sec() for s in self.scans.since(0.0)]),
                             ("tf", lambda: list(self.odom_tf))):
            name = f"/crowd_sim/withhold_{what}"
            rospy.wait_for_service(name, 10.0)
            withhold = rospy.ServiceProxy(name, SetBool)
            self.assertTrue(withhold(True).success)
            try:
                t0 = rospy.get_time()
                sim_sleep(2.0)
                after = [s for s in stamps() if s > t0 + 0.2]
                self.assertEqual(after, [], f"{what} went on while withheld")
                self.assertGreater(rospy.get_time(), t0 + 1.9, "the clock stood still")
                self.assertGreater(self.odom.last().header.stamp.to_sec(), t0 + 1.5, "/odom stopped")
            finally:
                withhold(False)
            t1 = rospy.get_time()
            wait_until(lambda: any(s > t1 for s in stamps()), 10.0, f"{what} again")


if __name__ == "__main__":
    rospy.init_node("test_sim")
    rostest.rosrun("rl2", "test_sim", SimTest, sys.argv)
