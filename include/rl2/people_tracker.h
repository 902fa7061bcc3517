/// @file people_tracker.h
/// @brief People from a 2D lidar and a static map (ROS-free): the scan points that the map
/// does not explain, grouped into bodies, tracked from scan to scan with an alpha-beta filter
/// for their velocity. What rl2::CrowdPredictor needs to roll the crowd forward without the
/// simulator's state.
///
/// Per scan: the pose estimate is first aligned to the map: Gauss-Newton steps (at most
/// `align_iterations`, on at most `align_points` beams) on the distances of the beams' end
/// points to the mapped obstacles' faces, points more than 2 x static_margin from every face
/// left out (people), the correction bounded by `align_xy` per axis and `align_yaw`; the
/// estimate stands unless the aligned pose fits the map better. A localization error of a
/// degree puts the walls 5 cm off per 3 m of range, and without it the walls' points would be people. Then a beam's end point (in the map
/// frame, from the aligned pose) farther
/// than `static_margin` from every mapped obstacle is a person point; consecutive person
/// points closer than `segment_gap` form one segment, split into equal parts when wider than
/// `max_width` (people shoulder to shoulder). The lidar sees the near side of a body: the
/// centre is put `radius` * pi / 4 behind the segment's mean, away from the robot (the mean
/// depth of a half circle seen from afar). Detections are matched to the tracks' predicted
/// positions (nearest pairs first, within `gate`); a matched track is corrected with the
/// alpha-beta filter, an unmatched detection starts a track (velocity 0 until its second
/// sighting), and a track unseen for longer than `coast` is dropped.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/distance_field.h"
#include "rl2/occupancy_grid.h"
#include "rl2/pose2d.h"

namespace rl2 {

struct PeopleTrackerSettings {
  double static_margin = 0.15;  ///< [m] points farther than this from the static map are people
  double segment_gap = 0.3;     ///< [m] consecutive person points farther apart start a new segment
  double max_width = 0.8;       ///< [m] wider segments are split into parts at most this wide
  int min_points = 2;           ///< segments with fewer points are ignored (noise, a pole's edge)
  double radius = 0.25;         ///< [m] assumed body radius (the simulator's people: 0.2-0.3 m)
  double gate = 0.6;            ///< [m] a detection this far from a track's prediction can be it
  double alpha = 0.6;           ///< position gain of the alpha-beta filter
  double beta = 0.3;            ///< velocity gain (per update: v += beta / dt * residual)
  double max_speed = 2.5;       ///< [m/s] velocity estimates are capped here
  double coast = 0.5;           ///< [s] an unseen track is kept (extrapolated) this long
  double align_yaw = 0.1;       ///< [rad] the scan is aligned to the map within this of the estimate's heading
  double align_xy = 0.3;        ///< [m] and within this of its position, per axis
  int align_iterations = 10;    ///< Gauss-Newton steps at most (0: no alignment)
  int align_points = 120;       ///< at most this many beams (evenly spread) take part
  /// Bodies from each segment by a fixed-radius circle fit (fitBodies) instead of the
  /// equal-parts split and the pushed-back mean.
  bool fit_bodies = false;
  double body_span = 0.75;      ///< [m] one body's points lie within this of each other (fit_bodies)
  double split_cost = 16.0;     ///< a body more costs this many squared range_sigma (fit_bodies)
  double range_sigma = 0.05;    ///< [m] the lidar's range noise (fit_bodies' residual scale)
  void validate() const;        ///< throws std::invalid_argument naming the bad field
};

struct TrackedPerson {
  uint32_t id = 0;
  double x = 0, y = 0;    ///< [m] map frame, at `stamp`
  double vx = 0, vy = 0;  ///< [m/s]
  double stamp = 0;       ///< [s] time of the last sighting
  int hits = 0;           ///< sightings so far (velocity is known from the second)
};

/// Body centres [x0, y0, x1, y1, ...] of one segment's points (px, py; beam order, map
/// frame) seen from (ox, oy): the points are cut into consecutive runs, each within `span`
/// of its first point, that minimise the runs' misfit to a circle of `radius` (squared
/// distances to it over sigma^2, each capped at 3 sigma: stray points cost little) plus
/// `split_cost` per run; each run of at least `min_points` gives its circle's centre
/// (Gauss-Newton from the run's mean pushed back from the origin). O(points x run length^2).
std::vector<double> fitBodies(const std::vector<double>& px, const std::vector<double>& py, double ox, double oy,
                              double radius, double span, double split_cost, double sigma, int min_points);

class PeopleTracker {
 public:
  /// Throws std::invalid_argument for a null map or invalid settings.
  PeopleTracker(std::shared_ptr<const OccupancyGrid> grid, const PeopleTrackerSettings& settings = {});

  /// Forgets every track.
  void reset();

  /// One scan taken at time t [s] from `pose` (map frame): REP 117 ranges [m] over
  /// angle_min + i * angle_increment; readings outside (range_min, range_max) or non-finite
  /// see nothing. Throws std::invalid_argument on a non-finite pose or time, a time before
  /// the last scan's, or a bad scan layout.
  void update(double t, const Pose2D& pose, const float* ranges, size_t n, double angle_min, double angle_increment,
              double range_min, double range_max);

  const std::vector<TrackedPerson>& tracks() const { return tracks_; }
  /// The last scan's pose after the alignment to the map (the estimate when alignment is off).
  const Pose2D& alignedPose() const { return aligned_; }
  /// This scan's detections (x, y of body centres, map frame).
  const std::vector<double>& detections() const { return detections_; }
  /// The tracks as people for CrowdPredictor, extrapolated to time t at their velocities.
  std::vector<Pedestrian> people(double t) const;
  const PeopleTrackerSettings& settings() const { return s_; }

 private:
  std::shared_ptr<const OccupancyGrid> grid_;
  DistanceField df_;
  PeopleTrackerSettings s_;
  std::vector<TrackedPerson> tracks_;
  std::vector<double> detections_;
  uint32_t next_id_ = 0;
  double last_t_ = -1e300;
  Pose2D aligned_;
  std::vector<double> lx_, ly_;  ///< this scan's end points in the robot frame (valid beams)
  std::vector<size_t> beam_;     ///< and their beam indices

  Pose2D align(const Pose2D& pose) const;
};

}  // namespace rl2
