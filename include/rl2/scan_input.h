/// @file scan_input.h
/// @brief A lidar scan as the RL planner's network reads it: checked (REP 117), put in the
/// training layout (beams evenly over 360 degrees from -pi) and scaled to [0, 1].
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rl2 {

/// A scan with more than this fraction of NaN (REP 117 "invalid") readings is not used:
/// it says nothing about the space around the robot and must not read as free space.
constexpr double kMaxInvalidBeams = 0.5;

/// Why a scan is unusable ("" if it is fine): no readings, non-finite or zero angle
/// increment, or more than kMaxInvalidBeams of the readings NaN (+Inf, "nothing in
/// range", is fine).
std::string scanProblem(const float* ranges, size_t n, double angle_min, double angle_increment);

/// The scan in the training layout: `beams` readings at -pi + 2 pi i / beams. A scan
/// already in that layout is copied; any other is resampled by angle (nearest beam);
/// angles it does not cover read +Inf (nothing seen).
std::vector<float> toTrainingLayout(const float* ranges, size_t n, double angle_min, double angle_increment, int beams);

/// Readings [m] -> [0, 1] in place: NaN and beyond max_range -> 1, negative (-Inf, "too
/// close") -> 0, else r / max_range.
void normalizeScan(float* ranges, size_t n, double max_range);

}  // namespace rl2
