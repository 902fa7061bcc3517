/// @file frames.h
/// @brief The tf frame names rl2's nodes use unless told otherwise (REP 105), in one place:
/// every node's frame parameter (~global_frame, ~odom_frame, ~base_frame, amcl's
/// ~global_frame_id / ~odom_frame_id / ~base_frame_id, the simulator's ~scan_frame) defaults
/// to these; Python reads them as rl2._core.FRAMES.
#pragma once

namespace rl2 {
namespace frames {

constexpr const char* kGlobal = "map";           ///< the map frame (localizer's global frame)
constexpr const char* kOdom = "odom";            ///< odometry's frame
constexpr const char* kBase = "base_footprint";  ///< the robot's base (on the floor, x forward)
constexpr const char* kScan = "base_scan";       ///< the simulated lidar's frame

}  // namespace frames
}  // namespace rl2
