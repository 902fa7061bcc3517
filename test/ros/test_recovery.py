#!/usr/bin/env python3
"""rostest: the mode switcher enters recovery on a localizer jump (and restarts the
localizer from the odometry prediction), its thresholds follow dynamic_reconfigure, and
the recovery selector publishes markers and chooses the point the critic favours. The
switcher's enter hold runs on its clock when the localizer stops updating; with the map
and scans, its veto keeps a localizer the scan agrees with (the odometry drifted) and lets
a jump the scan disagrees with through. A selector given a map message with a turned
origin places its points with the origin's yaw."""

import math
import sys
import threading
import unittest

import dynamic_reconfigure.client
import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PointStamped, PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float32, Float32MultiArray, String
from visualization_msgs.msg import MarkerArray

from rl2 import _core
from rl2.nav.recovery_points import compute_recovery_points, load_settings, recovery_points_for_map
from rl2.nav.recovery_selector import SelectorSettings, select
from rl2.srv import ScoreGoals, ScoreGoalsResponse
from wait_util import wait_until

FAVOURED = 3  # index of the recovery point the stand-in critic likes


class RecoveryNodesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import rospkg
        path = rospkg.RosPack().get_path("rl2") + "/maps/corridor.yaml"
        cls.map_path = path
        cls.points = recovery_points_for_map(path, load_settings()).points
        cls.lock = threading.Lock()
        cls.mode, cls.initialpose, cls.target, cls.markers, cls.scores = None, None, None, None, None
        rospy.Subscriber("/mode_switcher/mode", String, lambda m: setattr(cls, "mode", m.data))
        rospy.Subscriber("/initialpose", PoseWithCovarianceStamped, lambda m: setattr(cls, "initialpose", m))
        rospy.Subscriber("/recovery_selector/target", PointStamped, lambda m: setattr(cls, "target", m))
        rospy.Subscriber("/recovery_selector/markers", MarkerArray, lambda m: setattr(cls, "markers", m))
        rospy.Subscriber("/recovery_selector/scores", Float32MultiArray, lambda m: setattr(cls, "scores", m))
        cls.odom_pub = rospy.Publisher("/odom", Odometry, queue_size=5)
        cls.pose_pub = rospy.Publisher("/amcl_pose", PoseWithCovarianceStamped, queue_size=5)
        cls.match_pub = rospy.Publisher("/match_score", Float32, queue_size=5)
        cls.goal_pub = rospy.Publisher("/move_base/current_goal", PoseStamped, queue_size=1, latch=True)
        cls.init_pub = rospy.Publisher("/initialpose", PoseWithCovarianceStamped, queue_size=1)
        cls.map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
        cls.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=5)
        cls.grid = _core.load_map(path)
        cls.caster = _core.RayCaster(cls.grid, 6.0)
        cls.critic_calls = 0
        rospy.Service("/local_planner/score_goals", ScoreGoals, cls.fake_critic)
        wait_until(lambda: cls.mode is not None, 30, "the switcher's mode")
        cls.t = 0.0

    @classmethod
    def fake_critic(cls, req):
        cls.critic_calls += 1
        v = [0.0] * len(req.goals)
        v[FAVOURED] = 100.0
        return ScoreGoalsResponse(values=v)

    def feed(self, seconds, offset=(0.0, 0.0), cov=0.01, match=0.9, scan_offset=None, drift=(0.0, 0.0)):
        """Robot driving along x at 0.5 m/s; the localizer reports truth + offset (+ drift [m/s]
        x the time since this feed began); with scan_offset, a scan of the map cast at truth +
        scan_offset ("localizer": where the localizer is) comes before each pose. Returns the
        last offset."""
        for k in range(int(seconds * 10)):
            self.__class__.t += 0.1
            t = self.t
            offset_now = (offset[0] + drift[0] * 0.1 * (k + 1), offset[1] + drift[1] * 0.1 * (k + 1))
            if scan_offset is not None:
                scan_at = offset_now if scan_offset == "localizer" else scan_offset
                pose = np.array([[10.0 + 0.5 * t + scan_at[0], 6.0 + scan_at[1], 0.0]])
                scan = LaserScan(angle_min=-math.pi, angle_increment=2 * math.pi / 360, range_min=0.1, range_max=6.0)
                scan.header.stamp, scan.header.frame_id = rospy.Time.from_sec(1000 + t), "base_footprint"
                scan.angle_max = scan.angle_min + 359 * scan.angle_increment
                scan.ranges = np.asarray(self.caster.cast_scans(pose), dtype=np.float32)[0].tolist()
                self.scan_pub.publish(scan)
            o = Odometry()
            o.header.stamp = rospy.Time.from_sec(1000 + t)
            o.pose.pose.position.x, o.pose.pose.position.y = 0.5 * t + 7.0, 1.0  # the odom frame is shifted
            o.pose.pose.orientation.w = 1.0
            self.odom_pub.publish(o)
            p = PoseWithCovarianceStamped()
            p.header.stamp, p.header.frame_id = rospy.Time.from_sec(1000 + t), "map"
            p.pose.pose.position.x, p.pose.pose.position.y = 10.0 + 0.5 * t + offset_now[0], 6.0 + offset_now[1]
            p.pose.pose.orientation.w = 1.0
            p.pose.covariance[0] = p.pose.covariance[7] = cov / 2
            self.match_pub.publish(Float32(match))
            rospy.sleep(0.02)
            self.pose_pub.publish(p)
            rospy.sleep(0.03)
        return offset_now

    def test_1_markers_for_every_point(self):
        wait_until(lambda: self.markers is not None, 30, "recovery point markers")
        spheres = [m for m in self.markers.markers if m.ns == "recovery_points"][0]
        self.assertEqual(len(spheres.points), len(self.points))

    def test_2_jump_enters_recovery_and_restarts_localizer(self):
        self.feed(2.0)
        self.assertEqual(self.mode, "normal")
        truth_x = 10.0 + 0.5 * self.t
        self.feed(1.5, offset=(0.0, 5.0))  # locked onto a wrong place 5 m away
        wait_until(lambda: self.mode == "recovery", 5, "recovery mode")
        wait_until(lambda: self.initialpose is not None, 5, "a localizer restart on /initialpose")
        ip = self.initialpose.pose.pose.position
        self.assertAlmostEqual(ip.y, 6.0, delta=0.05)   # the odometry prediction, not the jumped pose
        self.assertLess(abs(ip.x - truth_x), 1.5)

    def test_3_selector_follows_the_critic_when_weighted_up(self):
        client = dynamic_reconfigure.client.Client("/recovery_selector", timeout=10)
        client.update_configuration({"w_rl": 10.0})
        g = PoseStamped()
        g.header.frame_id = "map"
        g.pose.position.x, g.pose.position.y = 59.0, 6.0
        self.goal_pub.publish(g)
        self.__class__.target = None
        wait_until(lambda: self.target is not None, 10, "a recovery target")
        wait_until(lambda: self.target is not None and
                   math.hypot(self.target.point.x - self.points[FAVOURED][0],
                              self.target.point.y - self.points[FAVOURED][1]) < 1e-3, 5, "the favoured point")
        self.assertGreater(self.critic_calls, 0)
        wait_until(lambda: self.scores is not None, 5, "the scores")  # published with the target
        self.assertEqual(len(self.scores.data), len(self.points))
        # without the critic's weight, corner shares and the distance to the goal decide
        client.update_configuration({"w_rl": 0.0})
        rp = recovery_points_for_map(self.map_path, load_settings())
        best = select(np.zeros(len(rp.points)), rp.weights, rp.points, (59.0, 6.0), SelectorSettings(w_rl=0.0)).index
        self.assertNotEqual(best, FAVOURED)
        wait_until(lambda: math.hypot(self.target.point.x - self.points[best][0],
                                      self.target.point.y - self.points[best][1]) < 1e-3, 5, "the critic-free choice")

    def test_4_recovery_ends_once_confident_and_thresholds_reconfigure(self):
        self.feed(2.0, cov=0.01)  # confident, good match: back to normal after leave_hold
        wait_until(lambda: self.mode == "normal", 5, "normal mode")
        client = dynamic_reconfigure.client.Client("/mode_switcher", timeout=10)
        client.update_configuration({"eta": 10.0})
        self.feed(1.5, offset=(0.0, 5.0))  # the same 5 m jump is now below eta
        self.assertEqual(self.mode, "normal")

    def test_5_initial_pose_is_a_trusted_fix(self):
        client = dynamic_reconfigure.client.Client("/mode_switcher", timeout=10)
        client.update_configuration({"eta": 1.5})  # back to the default
        self.feed(2.0)  # confident, good match: normal, anchored on these updates
        wait_until(lambda: self.mode == "normal", 5, "normal mode")
        # a user's pose estimate 4 m north of where the updates were: the new anchor
        p = PoseWithCovarianceStamped()
        p.header.frame_id = "map"
        p.pose.pose.position.x, p.pose.pose.position.y = 10.0 + 0.5 * self.t, 10.0
        p.pose.pose.orientation.w = 1.0
        wait_until(lambda: self.init_pub.get_num_connections() > 0, 5, "the switcher on /initialpose")
        self.init_pub.publish(p)
        rospy.sleep(0.5)
        # the localizer follows it, matching too poorly for any update to be trusted: no
        # deviation from the given pose, so still normal (without the trust: a 4 m jump)
        self.feed(1.5, offset=(0.0, 4.0), match=0.2)
        self.assertEqual(self.mode, "normal")
        # a jump from there is measured against the given pose, though no update was trusted
        self.feed(1.5, offset=(0.0, 9.0), match=0.2)
        wait_until(lambda: self.mode == "recovery", 5, "recovery after a jump from the given pose")

    def test_6_enter_hold_runs_on_the_clock_when_updates_stop(self):
        # a robot that freezes right after its filter jumps: one jumped update, then none
        # (the filter updates on motion only); the hold must still run out on the clock
        self.feed(2.0)
        wait_until(lambda: self.mode == "normal", 5, "normal mode")
        self.feed(1.0)
        self.feed(0.1, offset=(0.0, 5.0))  # one update, 5 m off; stamps keep their own time base
        rospy.sleep(0.2)
        self.assertEqual(self.mode, "normal")  # the 0.5 s hold has not run out
        wait_until(lambda: self.mode == "recovery", 5, "recovery with no further localizer update")


    def test_7_veto_keeps_the_localizer_the_scan_agrees_with(self):
        self.publish_map()
        client = dynamic_reconfigure.client.Client("/mode_switcher", timeout=10)
        client.update_configuration({"eta": 1.5, "veto_ratio": 1.25})
        self.feed(2.0, scan_offset=(0.0, 0.0))  # confident, good match, the scans agree
        wait_until(lambda: self.mode == "normal", 5, "normal mode")
        restarts = self.initialpose
        # the odometry drifts 0.3 m/s sideways (the localizer, reporting the truth, moves off
        # the prediction that fast), a crowd keeps the match low, and the scans agree with the
        # localizer: once 1.5 m off, no recovery, no restart (sideways: a shift along the
        # corridor's featureless middle fits both poses alike, ratio ~1, and is never vetoed)
        last = self.feed(6.0, match=0.2, scan_offset="localizer", drift=(0.0, -0.3))
        self.assertEqual(self.mode, "normal")
        self.assertIs(self.initialpose, restarts)
        # from there (the localizer's pose of the veto is the new fix), the localizer jumps 2 m
        # back north, the scans disagree: a jump is never vetoed
        t0 = self.t
        self.feed(2.0, offset=(0.0, last[1] + 2.0), match=0.2, scan_offset=last)
        wait_until(lambda: self.mode == "recovery", 5, "recovery after a jump the scans disagree with")
        wait_until(lambda: self.initialpose is not restarts, 5, "the localizer restart")
        # restarted at the prediction (the fix of the veto, ~0.15 m short of where the scans were cast)
        p = self.initialpose.pose.pose.position
        self.assertAlmostEqual(p.x, 10.0 + 0.5 * (t0 + 0.6), delta=0.3)
        self.assertAlmostEqual(p.y, 6.0 + last[1], delta=0.3)

    def test_8_points_of_a_map_message_with_a_turned_origin(self):
        # the map's cells placed by an origin at (2, -1) turned by 0.5 rad: the selector's
        # points are the grid's points turned and shifted with it
        origin = (2.0, -1.0, 0.5)
        pub = rospy.Publisher("/map_turned", OccupancyGrid, queue_size=1, latch=True)
        got = {}
        rospy.Subscriber("/recovery_selector_map/markers", MarkerArray,
                         lambda m: got.setdefault("points", [(p.x, p.y) for p in m.markers[0].points]))
        wait_until(lambda: pub.get_num_connections() > 0, 10, "the second selector on /map_turned")
        pub.publish(self.map_message(origin))
        wait_until(lambda: "points" in got, 60, "markers of the turned map's points")
        # the message carries the resolution as float32, which can move a point to the
        # neighbouring cell (a tie in the nearest free cell): equal within one cell
        res = float(np.float32(self.grid.resolution))
        flat = _core.OccupancyGrid(np.asarray(self.grid.data), res, (0.0, 0.0, 0.0))
        p = compute_recovery_points(flat, load_settings()).points
        c, s = math.cos(origin[2]), math.sin(origin[2])
        expected = np.stack([origin[0] + c * p[:, 0] - s * p[:, 1], origin[1] + s * p[:, 0] + c * p[:, 1]], axis=1)
        self.assertEqual(len(got["points"]), len(expected))
        d = np.linalg.norm(np.array(got["points"])[:, None] - expected[None], axis=2)
        self.assertLess(d.min(axis=1).max(), 1.5 * res)
        self.assertLess(d.min(axis=0).max(), 1.5 * res)

    def map_message(self, origin=None):
        g = self.grid
        x, y, yaw = g.origin if origin is None else origin
        m = OccupancyGrid()
        m.header.frame_id = "map"
        m.info.resolution, m.info.width, m.info.height = g.resolution, g.width, g.height
        m.info.origin.position.x, m.info.origin.position.y = x, y
        m.info.origin.orientation.z, m.info.origin.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        m.data = np.asarray(g.data, dtype=np.int8).reshape(-1).tolist()
        return m

    def publish_map(self):
        self.map_pub.publish(self.map_message())


if __name__ == "__main__":
    rospy.init_node("test_recovery")
    rostest.rosrun("rl2", "recovery_nodes", RecoveryNodesTest, sys.argv)
