/// @file tf_wait.h
/// @brief Waiting for a transform, polled on the wall clock. tf2_ros::Buffer's lookupTransform /
/// canTransform with a timeout poll with 10 ms sleeps on ROS time: under the simulator's /clock,
/// which moves in 0.1 s steps, a transform a few ms late made the caller sleep until the next
/// step, 100 ms at real-time factor 1 (and for as long as the clock stands still, e.g. while the
/// simulator is paused). The timeout itself stays on ROS time: a wall-clock timeout (session 38's
/// first version) ended before the transform's tick when the simulator ran slower than real
/// time, and the costmap then starved (rostest navigation.test under CI's load).
#pragma once

#include <ros/time.h>
#include <tf2_ros/buffer.h>

#include <string>

namespace rl2 {
namespace ros_glue {

/// [s, ROS time] how long the localizer and the costmaps wait for the tf at a scan's stamp
/// (the local planner, whose command waits with it, waits 50 ms of wall time: local_planner.cpp).
constexpr double kScanTfWait = 0.1;
/// [s, wall clock] the longest wait while the ROS clock stands still (a paused simulator).
constexpr double kStoppedClockWait = 1.0;

/// Polls `buffer` (every 0.5 ms of wall time) until it can transform `source` -> `target` at
/// `at`, for at most `timeout` [s] of ROS time and kStoppedClockWait of wall time; returns the
/// wall time waited [s]. The lookup after it (without a timeout) throws as tf2 would when the
/// transform still is not there.
double waitForTransform(const tf2_ros::Buffer& buffer, const std::string& target, const std::string& source,
                        const ros::Time& at, double timeout);

}  // namespace ros_glue
}  // namespace rl2
