"""Shared by the rostest nodes: poll a condition in wall time."""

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
