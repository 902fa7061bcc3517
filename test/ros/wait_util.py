"""Shared by the rostest nodes: poll a condition in wall time; relay (or withhold, or corrupt) scans."""

import time

import rospy


def wait_until(pred, timeout, what):
    """Returns once pred() holds; raises AssertionError after `timeout` wall seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and not rospy.is_shutdown():
        if pred():
            return
        time.sleep(0.02)
    raise AssertionError(f"timed out waiting for {what}")


class ScanRelay:
    """Relays /scan to /scan_relay (the node under test listens there), or withholds
    (mode "off") or corrupts ("empty", "nan") the scans; last_relayed = sim time of the
    last scan passed on."""

    def __init__(self):
        from sensor_msgs.msg import LaserScan
        self.mode = "on"
        self.last_relayed = None
        self.pub = rospy.Publisher("/scan_relay", LaserScan, queue_size=1, tcp_nodelay=True)
        rospy.Subscriber("/scan", LaserScan, self.on_scan, queue_size=1, tcp_nodelay=True)

    def on_scan(self, msg):
        mode = self.mode
        if mode == "off":
            return
        if mode == "empty":
            msg.ranges = []
        elif mode == "nan":
            msg.ranges = [float("nan")] * len(msg.ranges)
        self.pub.publish(msg)
        self.last_relayed = rospy.get_time()
