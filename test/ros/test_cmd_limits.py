#!/usr/bin/env python3
"""rostest (issue 41.3): through a crowded episode of nav.launch (~scenario's goal) every
command on /cmd_vel is within the robot's velocity limits, and every step between
consecutive commands within acc * dt (dt: between their sending, from the limiter's
~sent copy, which must carry the same commands); commands came, the robot moved, and the
simulator never had to clamp one. The planners' own commands (/cmd_vel_raw) are counted
by publisher for how far they went beyond the limits, for the log."""

import math
import sys
import threading
import time
import unittest

import actionlib
import rospy
import rostest
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log

from rl2 import _core
from rl2.sim.scenario import load_scenario
from wait_util import wait_until

EPS = 1e-6  # [m/s, rad/s] float64 round-off of the limiter's arithmetic, nothing more


def limits():
    """The limits the graph was given (the limiter's parameters, as launch/move_base.launch
    sets them), else the robot's defaults (rl2::DiffDriveSettings)."""
    d = _core.DiffDriveSettings()
    get = lambda name, default: float(rospy.get_param("/cmd_limiter/" + name, default))
    return {"v_max": get("max_vel_x", d.v_max), "v_min": get("min_vel_x", d.v_min),
            "w_max": get("max_vel_theta", d.w_max), "acc_v": get("acc_lim_x", d.acc_v),
            "acc_w": get("acc_lim_theta", d.acc_w)}


class CmdLimitsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = threading.Lock()
        cls.out, cls.sent, cls.raw, cls.path, cls.sim_clamps = [], [], [], [], []
        cls.logs = 0  # /rosout messages received: the simulator's clamp warnings would be among them
        cls.subs = [
            rospy.Subscriber("/cmd_vel", Twist, cls.on_out, queue_size=200, tcp_nodelay=True),
            rospy.Subscriber("/cmd_limiter/sent", TwistStamped, cls.on_sent, queue_size=200, tcp_nodelay=True),
            rospy.Subscriber("/cmd_vel_raw", Twist, cls.on_raw, queue_size=200, tcp_nodelay=True)]
        rospy.Subscriber("/ground_truth/odom", Odometry, cls.on_truth, queue_size=5)
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=100)
        cls.client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
        assert cls.client.wait_for_server(rospy.Duration(90)), "no move_base action server"
        end = time.monotonic() + 60
        while time.monotonic() < end and not (cls.path and all(s.get_num_connections() > 0 for s in cls.subs)):
            time.sleep(0.1)
        assert cls.path, "no ground truth"
        assert all(s.get_num_connections() > 0 for s in cls.subs), "not connected to the command topics"
        # a goal sent before the localizer has the initial pose is planned from its default pose
        # (seen: "unreachable from the start" 2 s before crowd_sim's initial pose was taken)
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, cls.on_estimate, queue_size=1)
        wait_until(cls.localized, 60, "the localizer's estimate within 0.5 m of the truth")

    estimate = None  # (x, y) of the latest /amcl_pose

    @classmethod
    def on_estimate(cls, msg):
        p = msg.pose.pose.position
        with cls.lock:
            cls.estimate = (p.x, p.y)

    @classmethod
    def localized(cls):
        with cls.lock:
            return cls.estimate is not None and math.hypot(cls.estimate[0] - cls.path[-1][1],
                                                           cls.estimate[1] - cls.path[-1][2]) < 0.5

    @classmethod
    def on_out(cls, msg):
        with cls.lock:
            cls.out.append((rospy.get_time(), msg.linear.x, msg.angular.z))

    @classmethod
    def on_sent(cls, msg):
        with cls.lock:
            cls.sent.append((msg.header.stamp.to_sec(), rospy.get_time(), msg.twist.linear.x, msg.twist.angular.z))

    @classmethod
    def on_raw(cls, msg):
        with cls.lock:
            cls.raw.append((rospy.get_time(), msg._connection_header.get("callerid", "?"), msg.linear.x, msg.angular.z))

    @classmethod
    def on_truth(cls, msg):
        p = msg.pose.pose.position
        with cls.lock:
            cls.path.append((rospy.get_time(), p.x, p.y))

    @classmethod
    def on_log(cls, msg):
        with cls.lock:
            cls.logs += 1
            if msg.name == "/crowd_sim" and "outside the limits" in msg.msg:
                cls.sim_clamps.append(msg.msg)

    def test_commands_within_the_limits(self):
        lim = limits()
        seconds = float(rospy.get_param("~seconds", 25.0))
        scenario = load_scenario(rospy.get_param("~scenario", "supermarket"))
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.header.stamp = rospy.Time.now()
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = scenario.goal.center
        goal.target_pose.pose.orientation.w = 1.0
        with self.lock:
            start = len(self.path) - 1
        t0 = rospy.get_time()
        self.client.send_goal(goal)
        rospy.sleep(seconds)  # sim time
        self.client.cancel_goal()
        rospy.sleep(2.0)  # the cancel's stop ramp goes out too
        with self.lock:
            out, sent, raw, path, sim_clamps, logs = (list(self.out), list(self.sent), list(self.raw),
                                                       self.path[start:], list(self.sim_clamps), self.logs)

        # what the planners asked for, before the limiter
        beyond, steep, last, gaps = {}, {}, {}, {}
        for t, who, v, w in raw:
            if not (lim["v_min"] - EPS <= v <= lim["v_max"] + EPS and abs(w) <= lim["w_max"] + EPS):
                beyond.setdefault(who, []).append((round(v, 2), round(w, 2)))
            if who in last:
                tp, vp, wp = last[who]
                dt = max(t - tp, 0.1)  # receive times, one sim clock tick at least: a rough count
                if abs(v - vp) > lim["acc_v"] * dt + EPS or abs(w - wp) > lim["acc_w"] * dt + EPS:
                    steep[who] = steep.get(who, 0) + 1
                if t - tp >= 0.5 and (vp, wp) != (0.0, 0.0):
                    gaps[who] = gaps.get(who, 0) + 1
            last[who] = (t, v, w)
        moved = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(path, path[1:]))
        print(f"cmd_limits: {len(out)} commands on /cmd_vel in {rospy.get_time() - t0:.1f} s of sim time, robot "
              f"moved {moved:.2f} m; planners' /cmd_vel_raw: {len(raw)} commands, beyond the velocity limits "
              f"{ {k: len(b) for k, b in beyond.items()} } (e.g. {[b[:3] for b in beyond.values()]}), steps beyond "
              f"the acceleration limits (roughly) {steep}, silences >= 0.5 s while moving {gaps}", flush=True)

        self.assertGreaterEqual(len(out), 5 * seconds, "too few commands on /cmd_vel (the planners run at 10 Hz)")
        self.assertGreater(moved, 1.0, "the robot hardly moved: the check would prove little")
        bad = [(v, w) for _, v, w in out if not (math.isfinite(v) and math.isfinite(w) and
                                                 lim["v_min"] - EPS <= v <= lim["v_max"] + EPS and
                                                 abs(w) <= lim["w_max"] + EPS)]
        self.assertEqual(bad, [], f"/cmd_vel beyond v in [{lim['v_min']}, {lim['v_max']}], |w| <= {lim['w_max']}")
        # ~sent is /cmd_vel again with the sending time: the same commands, in the same order
        self.assertEqual([(v, w) for _, v, w in out], [(v, w) for _, _, v, w in sent],
                         "the limiter's ~sent differs from /cmd_vel")
        self.assertTrue(all(a[0] <= b[0] for a, b in zip(sent, sent[1:])), "~sent's stamps go back in time")
        steps = []
        for (ta, _, va, wa), (tb, _, vb, wb) in zip(sent, sent[1:]):
            dt = tb - ta
            if abs(vb - va) > lim["acc_v"] * dt + EPS or abs(wb - wa) > lim["acc_w"] * dt + EPS:
                steps.append((round(tb, 2), round(dt, 3), (va, wa), (vb, wb)))
        self.assertEqual(steps, [], f"steps beyond acc_lim_x {lim['acc_v']} / acc_lim_theta {lim['acc_w']} times dt")
        self.assertGreater(logs, 0, "no /rosout message came: the simulator's clamp warnings would not either")
        self.assertEqual(sim_clamps, [], "the simulator clamped a command")


if __name__ == "__main__":
    rospy.init_node("test_cmd_limits")
    rostest.rosrun("rl2", "cmd_limits", CmdLimitsTest, sys.argv)
