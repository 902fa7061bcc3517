#!/usr/bin/env python3
"""rostest: the localizer nodelet's outputs and inputs."""

import math
import os
import sys
import threading
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float32
from std_srvs.srv import Empty


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wait_util import wait_until  # noqa: E402

class Latest:
    def __init__(self, topic, cls):
        self.msg, self.count = None, 0
        self.lock = threading.Lock()
        rospy.Subscriber(topic, cls, self.cb, queue_size=10)

    def cb(self, m):
        with self.lock:
            self.msg, self.count = m, self.count + 1


def yaw(q):
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


class LocalizerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.pose = Latest("/amcl_pose", PoseWithCovarianceStamped)
        cls.cloud = Latest("/particlecloud", PoseArray)
        cls.score = Latest("/match_score", Float32)
        cls.truth = Latest("/ground_truth/odom", Odometry)
        cls.cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=5)
        cls.initial = rospy.Publisher("/initialpose", PoseWithCovarianceStamped, queue_size=1, latch=True)
        cls.logs = []
        rospy.Subscriber("/rosout", Log, lambda m: cls.logs.append(m.msg), queue_size=200)
        cls.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=5)
        cls.tf = tf2_ros.Buffer()
        cls.listener = tf2_ros.TransformListener(cls.tf)

    def drive(self, v, seconds):
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            t = Twist()
            t.linear.x = v
            self.cmd.publish(t)
            rospy.sleep(0.1)

    def error(self):
        p, t = self.pose.msg.pose.pose.position, self.truth.msg.pose.pose.position
        return math.hypot(p.x - t.x, p.y - t.y)

    def test_1_publishes_and_tracks(self):
        wait_until(lambda: self.pose.msg is not None and self.truth.msg is not None, 60, "first /amcl_pose")
        self.drive(0.4, 6.0)
        n = self.pose.count
        self.drive(0.4, 2.0)
        self.assertGreater(self.pose.count, n, "amcl_pose keeps coming while the robot moves")
        self.assertLess(self.error(), 0.3)
        self.assertGreater(len(self.cloud.msg.poses), 50)
        self.assertEqual(self.pose.msg.header.frame_id, "map")
        cov = self.pose.msg.pose.covariance
        self.assertGreater(cov[0], 0.0)
        self.assertTrue(0.0 <= self.score.msg.data <= 1.0)
        self.assertGreater(self.score.msg.data, 0.5)
        t = self.tf.lookup_transform("map", "odom", rospy.Time(0), rospy.Duration(5.0))
        self.assertTrue(math.isfinite(t.transform.translation.x))
        # map -> base via tf agrees with amcl_pose.
        mb = self.tf.lookup_transform("map", "base_footprint", rospy.Time(0), rospy.Duration(5.0))
        p = self.pose.msg.pose.pose.position
        self.assertLess(math.hypot(mb.transform.translation.x - p.x, mb.transform.translation.y - p.y), 0.3)

    def test_2_initialpose_honoured(self):
        wait_until(lambda: self.truth.msg is not None, 30, "ground truth")
        t = self.truth.msg.pose.pose
        m = PoseWithCovarianceStamped()
        m.header.frame_id = "map"
        m.header.stamp = rospy.Time.now()
        m.pose.pose.position.x, m.pose.pose.position.y = t.position.x + 1.0, t.position.y - 0.5
        m.pose.pose.orientation = t.orientation
        m.pose.covariance[0] = m.pose.covariance[7] = 0.01
        m.pose.covariance[35] = 0.01
        n = self.pose.count
        self.initial.publish(m)
        wait_until(lambda: self.pose.count > n, 30, "amcl_pose after /initialpose")

        def near():  # an update already under way may publish once more from the old estimate
            p = self.pose.msg.pose.pose.position
            return math.hypot(p.x - m.pose.pose.position.x, p.y - m.pose.pose.position.y) < 0.4
        wait_until(near, 5, "an amcl_pose within 0.4 m of the requested initial pose")

    def test_2b_initialpose_in_a_wall_moves_to_free_space(self):
        m = PoseWithCovarianceStamped()
        m.header.frame_id = "map"
        m.header.stamp = rospy.Time.now()
        m.pose.pose.position.x, m.pose.pose.position.y = 7.95, 5.9  # inside the corridor's pillar
        m.pose.pose.orientation.w = 1.0
        m.pose.covariance[0] = m.pose.covariance[7] = 0.0025
        m.pose.covariance[35] = 0.01
        self.initial.publish(m)
        wait_until(lambda: any("moved to the nearest free cell" in x for x in self.logs), 30, "the snap warning")

        def beside_the_pillar():  # the pillar covers x 7.75-8.25, y 5.75-6.0
            p = self.pose.msg.pose.pose.position
            return 0.0 < math.hypot(p.x - 7.95, p.y - 5.9) < 0.5
        wait_until(beside_the_pillar, 10, "an amcl_pose next to the pillar")

    def test_3_global_localization_service(self):
        rospy.wait_for_service("/global_localization", 10)
        n = self.cloud.count
        rospy.ServiceProxy("/global_localization", Empty)()

        def spread():  # a cloud from an update already under way may still arrive after the call
            xs = [q.position.x for q in self.cloud.msg.poses]
            return self.cloud.count > n and len(xs) == 5000 and max(xs) - min(xs) > 30.0
        wait_until(spread, 30, "a cloud of 5000 particles spread over 30 m of the corridor")


    def wait_log(self, text, timeout=20):
        wait_until(lambda: any(text in m for m in self.logs), timeout, "log line containing '%s'" % text)

    def bad_scan(self, n=360, stamp=None, value=float("nan")):
        m = LaserScan()
        m.header.frame_id = "base_scan"
        m.header.stamp = stamp or rospy.Time.now()
        m.angle_min, m.angle_increment = -math.pi, 2 * math.pi / 360
        m.angle_max = m.angle_min + 359 * m.angle_increment
        m.range_min, m.range_max = 0.1, 6.0
        m.ranges = [value] * n
        return m

    def test_4_bad_input_is_survived(self):
        wait_until(lambda: self.pose.msg is not None, 30, "amcl_pose")
        for _ in range(3):
            self.scan_pub.publish(self.bad_scan(n=100))  # size disagrees with the angles
            rospy.sleep(0.1)
        self.wait_log("angles imply")
        ghost = self.bad_scan(value=3.0)
        ghost.header.frame_id = "no_such_laser_frame"  # missing tf: warning, no update
        self.scan_pub.publish(ghost)
        self.wait_log("no transform for scan")
        for value in (float("nan"), float("inf"), -1.0):
            self.scan_pub.publish(self.bad_scan(value=value))  # no usable beam: no crash
            rospy.sleep(0.1)
        bad = PoseWithCovarianceStamped()
        bad.header.frame_id = "map"
        # off the map: no free cell within initial_pose_snap (1.5 m; one in a wall moves to
        # free space, test 2b), rejected with the reason
        bad.pose.pose.position.x, bad.pose.pose.position.y = -5.0, -5.0
        bad.pose.pose.orientation.w = 1.0
        self.initial.publish(bad)
        self.wait_log("rejected: no known free cell")
        self.assertGreater(self.pose.msg.pose.pose.position.x, 0.0)  # the estimate did not go there
        # Still localizing (re-seeded at the truth: test 3 left a global cloud behind).
        good = PoseWithCovarianceStamped()
        good.header.frame_id = "map"
        good.pose.pose = self.truth.msg.pose.pose
        good.pose.covariance[0] = good.pose.covariance[7] = 0.01
        good.pose.covariance[35] = 0.01
        self.initial.publish(good)
        rospy.sleep(0.5)
        n = self.pose.count
        self.drive(0.3, 2.0)
        self.assertGreater(self.pose.count, n)
        self.assertLess(self.error(), 0.5)

    def test_5_time_going_backwards_resets(self):
        wait_until(lambda: self.pose.msg is not None, 30, "amcl_pose")
        past = rospy.Time.now() - rospy.Duration(5.0)
        self.scan_pub.publish(self.bad_scan(stamp=past, value=3.0))
        self.wait_log("time went backwards")


if __name__ == "__main__":
    rospy.init_node("test_localizer")
    rostest.rosrun("rl2", "test_localizer", LocalizerTest, sys.argv)
