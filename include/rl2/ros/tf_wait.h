/// @file tf_wait.h
/// @brief Waiting for a transform on the wall clock. The timeout of tf2_ros::Buffer's
/// lookupTransform / canTransform sleeps on ROS time: under the simulator's /clock, which moves
/// in 0.1 s steps, a transform a few ms late made the caller sleep until the next step, 100 ms
/// at real-time factor 1 (and for as long as the clock stands still, e.g. while the simulator is
/// paused). The localizer's 100 ms stalls delayed its map -> odom, and with it the local
/// planner's pose at the next scan's stamp (docs/studies/latency.md, session 38).
#pragma once

#include <ros/time.h>
#include <tf2_ros/buffer.h>

#include <string>

namespace rl2 {
namespace ros_glue {

/// [s, wall clock] how long the localizer and the costmaps wait for the tf at a scan's stamp
/// (the local planner, whose command waits with it, waits 50 ms: local_planner.cpp).
constexpr double kScanTfWait = 0.1;

/// Polls `buffer` (every 0.5 ms) until it can transform `source` -> `target` at `at`, for at
/// most `timeout` [s] of wall time; returns the wall time waited [s]. The lookup after it
/// (without a timeout) throws as tf2 would when the transform still is not there.
double waitForTransform(const tf2_ros::Buffer& buffer, const std::string& target, const std::string& source,
                        const ros::Time& at, double timeout);

}  // namespace ros_glue
}  // namespace rl2
