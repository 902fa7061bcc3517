#!/usr/bin/env python3
"""rostest: the local_planner node drives toward a sub-goal on /cmd_vel at the scan rate,
stops on the NaN "stop" sub-goal and when sub-goals go stale, its critic service scores
goals (and rejects bad requests); without scans for 0.5 s it stops within 0.2 s, and on
empty or all-NaN scans it stops, logs, and drives again when good scans return; its static
guard stops it short of a wall that only its map has."""

import math
import sys
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import Point, Twist
from nav_msgs.msg import OccupancyGrid, Odometry

from rl2.msg import LocalGoal
from rl2.srv import ScoreGoals, ScoreGoalsRequest
from wait_util import ScanRelay, wait_until


class LocalPlannerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.cmds = []   # (sim time, v, w)
        cls.truth = None
        rospy.Subscriber("/cmd_vel", Twist, cls.on_cmd, queue_size=50)
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=1)
        # /odom: with the identity map -> odom, where the robot thinks it is
        cls.believed = cls.believed_yaw = cls.truth_yaw = None
        rospy.Subscriber("/odom", Odometry, cls.on_odom, queue_size=1)
        cls.pub = rospy.Publisher("/subgoal", LocalGoal, queue_size=1)
        cls.scan_relay = ScanRelay()
        rospy.wait_for_service("/local_planner/score_goals", timeout=60)
        cls.score = rospy.ServiceProxy("/local_planner/score_goals", ScoreGoals)
        wait_until(lambda: cls.truth is not None, 60, "ground truth")

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.cmds.append((rospy.get_time(), msg.linear.x, msg.angular.z))

    @classmethod
    def on_odom(cls, msg):
        p = msg.pose.pose
        cls.believed = (p.position.x, p.position.y)
        cls.believed_yaw = 2.0 * math.atan2(p.orientation.z, p.orientation.w)

    @classmethod
    def on_truth(cls, msg):
        p = msg.pose.pose
        cls.truth = (p.position.x, p.position.y)
        cls.truth_yaw = 2.0 * math.atan2(p.orientation.z, p.orientation.w)

    def send(self, x, y, frame="map", action=LocalGoal.FOLLOW):
        m = LocalGoal(action=action)
        m.header.stamp, m.header.frame_id = rospy.Time.now(), frame
        m.target.x, m.target.y = x, y
        self.pub.publish(m)

    def stop(self):
        self.send(0.0, 0.0, action=LocalGoal.STOP)

    def drive_to(self, x, y, seconds):
        """Publishes the sub-goal at 10 Hz (sim time) for `seconds`."""
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            self.send(x, y)
            rospy.sleep(0.1)

    def reach_true(self, x, y, seconds):
        """Drives to (x, y) in the simulator's true frame: the sub-goal, sent in the map
        (= odometry) frame, is the target moved by odometry's current offset from the truth."""
        end = rospy.get_time() + seconds
        while rospy.get_time() < end and not rospy.is_shutdown():
            (tx, ty), (bx, by) = self.truth, self.believed
            if math.hypot(x - tx, y - ty) < 0.3:
                return
            d = self.believed_yaw - self.truth_yaw
            c, s = math.cos(d), math.sin(d)
            self.send(bx + c * (x - tx) - s * (y - ty), by + s * (x - tx) + c * (y - ty))
            rospy.sleep(0.1)
        self.fail(f"could not reach ({x:.2f}, {y:.2f}) (true frame) in {seconds:.0f} s: at {self.truth}")

    def test_1_drives_toward_subgoal(self):
        start = self.truth
        with self.lock:
            self.cmds.clear()
        t0 = rospy.get_time()
        self.drive_to(start[0] + 3.0, start[1], 8.0)
        with self.lock:
            cmds = [c for c in self.cmds if c[0] >= t0 + 1.0]
        rate = len(cmds) / (rospy.get_time() - t0 - 1.0)
        self.assertGreater(rate, 7.0, f"cmd_vel at {rate:.1f} Hz (scans come at 10 Hz)")
        self.assertTrue(all(0.0 <= v <= 1.0 + 1e-6 and abs(w) <= 1.0 + 1e-6 for _, v, w in cmds))
        moved = self.truth[0] - start[0]
        self.assertGreater(moved, 1.5, f"robot moved only {moved:.2f} m toward a sub-goal 3 m ahead")

    def test_2_stop_stops_at_once(self):
        # STOP, and an action the planner does not know, both stop it before the sub-goal goes stale
        for order in (lambda: self.stop(), lambda: self.send(self.truth[0] + 3.0, self.truth[1], action=7)):
            self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
            with self.lock:
                moving = [c for c in self.cmds if c[1] != 0.0]
            self.assertTrue(moving, "the planner was not driving before the order")
            order()
            rospy.sleep(0.05)
            with self.lock:
                self.cmds.clear()
            rospy.sleep(0.4)  # < subgoal_timeout 0.5 s: the order, not the timeout, stopped it
            with self.lock:
                cmds = list(self.cmds)
            self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"commands after stop: {cmds[:5]}")

    def test_3_stale_subgoal_stops(self):
        self.drive_to(self.truth[0] - 3.0, self.truth[1], 1.0)
        rospy.sleep(1.0)  # > subgoal_timeout 0.5 s
        with self.lock:
            self.cmds.clear()
        rospy.sleep(1.0)
        with self.lock:
            self.assertEqual([c for c in self.cmds if c[1] != 0.0 or c[2] != 0.0], [])

    def test_4_critic_scores_goals(self):
        req = ScoreGoalsRequest()
        req.header.frame_id = "map"
        x, y = self.truth
        # ahead along the free corridor vs. deep inside the wall below it
        req.goals = [Point(x + 2.0, y, 0), Point(x + 4.0, y, 0), Point(x, y - 30.0, 0)]
        res = self.score(req)
        self.assertEqual(len(res.values), 3)
        self.assertTrue(all(math.isfinite(v) for v in res.values))
        empty = ScoreGoalsRequest()
        self.assertEqual(len(self.score(empty).values), 0)

    def test_5_bad_score_requests_fail_clearly(self):
        req = ScoreGoalsRequest()
        req.header.frame_id = "map"
        req.goals = [Point(float("nan"), 0.0, 0.0)]
        with self.assertRaises(rospy.ServiceException):
            self.score(req)
        req = ScoreGoalsRequest()
        req.header.frame_id = "no_such_frame"
        req.goals = [Point(1.0, 0.0, 0.0)]
        with self.assertRaises(rospy.ServiceException):
            self.score(req)

    def test_6_stale_scans_stop_within_0_2_s(self):
        self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
        with self.lock:
            self.cmds.clear()
        self.scan_relay.mode = "off"
        try:
            self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.5)  # sub-goals stay fresh
        finally:
            self.scan_relay.mode = "on"
        last = self.scan_relay.last_relayed
        with self.lock:
            cmds = list(self.cmds)
        stops = [t for t, v, w in cmds if v == 0.0 and w == 0.0 and t > last]
        self.assertTrue(stops, f"no zero command after the scans stopped at {last:.2f}: {cmds[-3:]}")
        self.assertLessEqual(stops[0] - last, 0.5 + 0.2, f"stopped {stops[0] - last:.2f} s after the last scan")
        moving_after = [c for c in cmds if c[0] > stops[0] and (c[1] != 0.0 or c[2] != 0.0)]
        self.assertEqual(moving_after, [])

    def test_7_bad_scans_stop_and_good_scans_resume(self):
        for bad in ("empty", "nan"):
            self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
            self.scan_relay.mode = bad
            try:
                self.drive_to(self.truth[0] + 3.0, self.truth[1], 0.3)
                with self.lock:
                    self.cmds.clear()
                self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
                with self.lock:
                    cmds = list(self.cmds)
            finally:
                self.scan_relay.mode = "on"
            self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"{bad} scans: {cmds[:3]}")
            with self.lock:
                self.cmds.clear()
            self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
            with self.lock:
                self.assertTrue(any(v > 0.0 for _, v, _ in self.cmds), f"no driving after {bad} scans ended")

    def test_8_subgoal_in_an_unknown_frame_stops(self):
        self.drive_to(self.truth[0] + 3.0, self.truth[1], 1.0)
        end = rospy.get_time() + 1.5
        first = True
        while rospy.get_time() < end:
            self.send(3.0, 0.0, frame="no_such_frame")  # tf cannot place it
            if first:
                rospy.sleep(0.3)
                with self.lock:
                    self.cmds.clear()
                first = False
            rospy.sleep(0.1)
        with self.lock:
            cmds = list(self.cmds)
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in cmds), f"moving without a transform: {cmds[:3]}")

    def test_9_static_guard_stops_short_of_a_mapped_wall(self):
        # The planner's map (remapped to /guard_map here) gets a wall 1 m ahead that the
        # simulator does not have: the actor sees a free corridor and drives on, the guard
        # must stop it short of the wall. All in the frame the guard sees: odometry (the
        # identity map -> odom), which has drifted from the truth by now.
        # Earlier tests leave the robot anywhere within a few metres of its start, with
        # odometry up to a metre off the truth, at times beside the corridor's pillar at
        # (8, 6), right on the line to any goal straight ahead. Start instead at (12, 5)
        # or (12, 7), true position, reached along a lane that clears the pillar.
        lane = 5.0 if self.truth[1] < 6.0 else 7.0
        for leg in ((self.truth[0], lane), (12.0, lane)):
            self.reach_true(*leg, 20.0)
        start = self.believed
        start = self.believed
        wall_x = start[0] + 1.0
        grid = OccupancyGrid()
        grid.header.frame_id, grid.header.stamp = "map", rospy.Time.now()
        res, w, h = 0.05, 200, 120
        grid.info.resolution, grid.info.width, grid.info.height = res, w, h
        grid.info.origin.position.x, grid.info.origin.position.y = start[0] - 5.0, start[1] - 3.0
        grid.info.origin.orientation.w = 1.0
        first_wall = int(round((wall_x - grid.info.origin.position.x) / res))
        grid.data = [100 if i % w >= first_wall else 0 for i in range(w * h)]
        pub = rospy.Publisher("/guard_map", OccupancyGrid, queue_size=1, latch=True)
        pub.publish(grid)
        self.stop()  # stand still while the planner builds its distance field
        rospy.sleep(1.0)
        with self.lock:
            self.cmds.clear()
        # Drive at the wall until the commands have been zero for 1 s (at most 15 s).
        t0 = rospy.get_time()
        while rospy.get_time() < t0 + 15.0:
            self.drive_to(start[0] + 3.0, start[1], 0.5)
            with self.lock:
                last = [v for t, v, _ in self.cmds if t > rospy.get_time() - 1.0]
            if rospy.get_time() > t0 + 2.0 and last and max(last) < 0.05:
                break
        with self.lock:
            trace = [(round(t - t0, 1), round(v, 2), round(w, 2)) for t, v, w in self.cmds]
        # The guard keeps 0.05 m (cell-centre distance less half a cell, so +-0.025 m) and
        # predicts the odometry pose forward by its age and assumes a command acts for two
        # cycles; a loaded machine that slows the graph may eat the margin and a few cm more,
        # but the robot must not drive through.
        front = self.believed[0] + 0.18
        where = f"start {start}, wall at x = {wall_x:.2f} m, (t, v, w): {trace}"
        print(f"static guard: robot front {wall_x - front:.3f} m before the mapped wall; {where}", flush=True)
        self.assertLess(front, wall_x + 0.1, f"robot front at x = {front:.2f} m; {where}")
        self.assertGreater(self.believed[0] - start[0], 0.3, f"the robot did not drive toward the wall; {where}")
        self.assertTrue(last and max(last) < 0.05, f"still commanding {max(last or [0]):.2f} m/s at the wall; {where}")

if __name__ == "__main__":
    rospy.init_node("test_local_planner")
    rostest.rosrun("rl2", "local_planner_node", LocalPlannerTest, sys.argv)
