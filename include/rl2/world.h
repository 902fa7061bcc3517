/// @file world.h
/// @brief The in-process crowd world: map, pedestrians, robots, odometry and lidar,
/// stepped in lockstep at a fixed dt. The base of the ROS simulator, of training and
/// of the benchmark (one implementation for all three).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rl2/crowd.h"
#include "rl2/diff_drive.h"
#include "rl2/distance_field.h"
#include "rl2/lidar.h"
#include "rl2/odometry.h"
#include "rl2/ray_caster.h"

namespace rl2 {

struct WorldSettings {
  double dt = 0.1;              ///< [s] step length
  LidarSettings lidar;
  CrowdSettings crowd;
  DiffDriveSettings robot;
  OdometrySettings odometry;
  void validate() const;        ///< throws std::invalid_argument naming the bad field
};

/// What a robot hit during a step.
struct Collision {
  enum Kind { kWall = 0, kPedestrian = 1, kRobot = 2 };
  int robot = 0;      ///< robot index
  Kind kind = kWall;
  int other = -1;     ///< pedestrian id or robot index; -1 for walls
  double x = 0, y = 0;  ///< robot position [m]
  /// Fault: walls and robots, always the robot's; a pedestrian, the robot's when it was moving
  /// toward the person at contact (its velocity has a component toward the person's centre:
  /// HuNavSim's robot-on-person), otherwise the person's (a stopped robot, slower than
  /// kStoppedSpeed, is never at fault, as in nuPlan's at-fault collisions).
  bool by_robot = true;
};

/// [m/s] Slower than this a robot counts as stopped: a person's contact with it is the person's
/// fault (nuPlan's STOPPED_SPEED_THRESHOLD for an ego vehicle, 0.05 m/s).
constexpr double kStoppedSpeed = 0.05;

class World {
 public:
  /// `robot_starts`: one pose per robot. Throws std::invalid_argument when a start is
  /// in collision or pedestrians cannot be placed.
  World(std::shared_ptr<const OccupancyGrid> grid, const WorldSettings& settings, std::vector<Flow> flows,
        int pedestrians, const std::vector<Pose2D>& robot_starts, uint64_t seed);

  /// One step. `cmds` holds (v, w) per robot [m/s, rad/s]; bad values are sanitized
  /// (non-finite -> stop, out of limits -> clamped) and counted in rejectedCommands().
  void step(const double* cmds);

  /// Replaces the simulated pedestrians with recorded people (crowd_replay.h, Crowd::setRecording)
  /// from `start_time` [s] of the recording's clock on, none appearing on or next to a robot; the
  /// scans are taken anew. Throws std::invalid_argument for bad tracks.
  void setRecording(std::shared_ptr<const std::vector<RecordedTrack>> tracks, ReplayMode mode, double start_time);

  /// Teleports robot i (training resets): zero velocity, odometry restarted at `pose`,
  /// a fresh scan for robot i (the other robots' scans are left as they were). Throws std::invalid_argument if the pose is in collision.
  void resetRobot(int i, const Pose2D& pose);

  int numRobots() const { return static_cast<int>(robots_.size()); }
  double time() const { return time_; }
  long steps() const { return steps_; }
  const WorldSettings& settings() const { return settings_; }
  const OccupancyGrid& grid() const { return *grid_; }
  const DistanceField& distanceField() const { return df_; }
  const RayCaster& rayCaster() const { return caster_; }
  const Crowd& crowd() const { return *crowd_; }
  Crowd& mutableCrowd() { return *crowd_; }

  const RobotState& robot(int i) const { return robots_[i]; }
  const Odometry& odometry(int i) const { return odom_[i]; }
  /// Odometry-frame velocity (v, w) as the wheels measured it last step.
  double odomV(int i) const { return odom_v_[i]; }
  double odomW(int i) const { return odom_w_[i]; }
  bool slipping(int i) const { return odom_[i].slipping(); }

  /// Latest scans, numRobots() x beams, readings per REP 117.
  const std::vector<float>& scans() const { return scans_; }
  const std::vector<Collision>& collisions() const { return collisions_; }
  long rejectedCommands() const { return rejected_; }
  long clampedCommands() const { return clamped_; }

  /// True if a disc of radius r at (x, y) overlaps a wall (or leaves the map): wallGap < 0.
  bool hitsWall(double x, double y, double r) const;
  /// [m] Gap between a disc of radius r at (x, y) and the nearest wall (< 0: overlap).
  double wallGap(double x, double y, double r) const;
  size_t memoryBytes() const;

 private:
  void scanAll();
  void scanRobot(int i, size_t n_peds);
  bool robotHitsSomething(int i, const Pose2D& p, Collision* c) const;
  /// True if robot i moving from `from` to `to` overlaps anything it touches at `to`
  /// more than at `from` (a robot already in contact may turn in place or back off).
  bool movesDeeper(int i, const Pose2D& from, const Pose2D& to) const;
  /// Whether robot i, at `pose` moving at v [m/s] along its heading (|v| >= kStoppedSpeed),
  /// moves toward pedestrian `id`.
  bool movingToward(const Pose2D& pose, double v, int id) const;

  std::shared_ptr<const OccupancyGrid> grid_;
  WorldSettings settings_;
  DistanceField df_;
  RayCaster caster_;
  std::unique_ptr<Crowd> crowd_;
  std::vector<RobotState> robots_;
  std::vector<Odometry> odom_;
  std::vector<double> odom_v_, odom_w_;
  std::vector<float> scans_;
  std::vector<Collision> collisions_;
  std::vector<Circle> circles_;
  std::vector<Agent> agents_;
  Rng rng_;
  ScanGeometry geom_;
  double time_ = 0.0;
  long steps_ = 0;
  long rejected_ = 0, clamped_ = 0;
};

}  // namespace rl2
