/// @file crowd.h
/// @brief Pedestrian crowd: social-force model (Helbing & Molnar 1995, in the circular
/// form of Helbing, Farkas & Vicsek 2000) with flows between waypoints.
///
/// Each pedestrian accelerates toward its preferred velocity (v0 along the geodesic
/// direction to its next waypoint) and is pushed by exponential repulsion from other
/// pedestrians (anisotropic: people mind what is in front more), from walls (through the
/// map's distance field) and from robots (people react to robots, weighted by
/// robot_weight, and anticipate them: the repulsion uses the closest approach within
/// robot_anticipation seconds at current velocities, as in Zanlungo et al. 2011's
/// collision-predicting social force, so people step aside before a robot or a
/// stopped robot is reached), plus a body force on contact. A pedestrian blocked for longer
/// than its patience (progress along its way below stuck_speed) gives way: it walks back the
/// way it came for give_way_time seconds, then tries again, and the blocked people queued
/// behind it back off with it. Without that, two groups meeting in a doorway push against
/// each other for good (the plain social force has no way out of a standoff: in the corridor
/// scene about 15 of the 100 people stood still at any time, nearly all at the side rooms'
/// doors, some for the whole of a 300 s run).
/// Neighbours come from a uniform spatial grid, so a step is O(N). Moves that would enter or
/// cross a wall are cut short, so pedestrians never pass through walls. Deterministic for a
/// given seed.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rl2/crowd_replay.h"
#include "rl2/diff_drive.h"
#include "rl2/distance_field.h"
#include "rl2/navigation_field.h"
#include "rl2/orca.h"
#include "rl2/ray_caster.h"
#include "rl2/rng.h"

namespace rl2 {

/// How pedestrians avoid each other, robots and walls.
enum class CrowdModel {
  kSocialForce = 0,  ///< Helbing's social force (the file's description; the default)
  kOrca = 1,         ///< optimal reciprocal collision avoidance (orca.h): each takes the velocity nearest its
                     ///< preferred one (v0 along its route) that keeps it clear of its orca_max_neighbors nearest
                     ///< for orca_time_horizon, half the avoidance each (robots: robot_weight of it; the nearest
                     ///< wall: all of it); when no velocity is clear of all, the least violation, and a step that
                     ///< would still bring two bodies into overlap is cut short; routes and the give-way rule as
                     ///< for the social force
};

/// Parses "social_force" / "orca"; throws std::invalid_argument for anything else.
CrowdModel crowdModelFrom(const std::string& name);
const char* crowdModelName(CrowdModel model);

struct CrowdSettings {
  CrowdModel model = CrowdModel::kSocialForce;
  double orca_time_horizon = 2.0;      ///< [s] ORCA: other people are avoided this far ahead
  double orca_obstacle_horizon = 0.5;  ///< [s] ORCA: walls are avoided this far ahead
  double orca_margin = 0.05;           ///< [m] ORCA: people avoid each other (and robots) with this gap to spare:
                                       ///< in a jam the least-violation choice eats into it, not into the bodies
  int orca_max_neighbors = 10;         ///< ORCA: each one avoids at most this many people, the nearest (RVO2's
                                       ///< maxNeighbors)
  double orca_range = 5.0;             ///< [m] ORCA: people (and robots) this close are avoided; it must cover
                                       ///< orca_time_horizon x the speeds at which two can close in (2.4 m/s),
                                       ///< or people meet already in conflict and the program has no room
  double tau = 0.5;                ///< [s] relaxation time toward the preferred velocity
  double speed_min = 0.8;          ///< [m/s] preferred speeds are uniform in [min, max]
  double speed_max = 1.5;          ///< [m/s]
  double radius_min = 0.2;         ///< [m] body radii are uniform in [min, max]
  double radius_max = 0.3;         ///< [m]
  double max_speed_factor = 1.3;   ///< speed is capped at factor * preferred speed
  double ped_strength = 2.1;       ///< [m/s^2] pedestrian-pedestrian repulsion A
  double ped_range = 0.3;          ///< [m] pedestrian-pedestrian range B
  double anisotropy = 0.35;        ///< lambda: weight of what is behind (1 = isotropic)
  double wall_strength = 10.0;     ///< [m/s^2] wall repulsion A_w
  double wall_range = 0.1;         ///< [m] wall range B_w (was 0.2, at which a person at rest at a 1 m doorway
                                   ///< was held out of it: the two door posts pushed back as hard as it pulled)
  double robot_strength = 3.0;     ///< [m/s^2] robot repulsion A_r (before robot_weight)
  double robot_range = 0.4;        ///< [m] robot range B_r
  double robot_weight = 1.0;       ///< how much people mind robots (0 = ignore them)
  double robot_anticipation = 1.0; ///< [s] people judge a robot by the closest approach within
                                   ///< this horizon at current velocities (0 = distance now only)
  double body_stiffness = 120.0;   ///< [1/s^2] contact force per metre of overlap
  double patience = 4.0;           ///< [s] blocked this long, a pedestrian gives way (0 = never)
  double patience_spread = 0.5;    ///< each one's patience is patience x [1 - spread, 1 + spread], fixed
                                   ///< by its id (two who block each other do not give way together)
  double stuck_speed = 0.1;        ///< [m/s] progress along its wanted direction below this is blocked
  double give_way_time = 3.0;      ///< [s] how long it walks back the way it came
  double give_way_speed = 0.5;     ///< giving way it walks at this fraction of its preferred speed
  double give_way_reach = 0.6;     ///< [m] a blocked person this close (gap) behind one who gives way,
                                   ///< wanting to go the same way, gives way with it (a queue backs off)
  double respawn_clearance = 1.0;  ///< [m] a respawning pedestrian (FlowMode::kRespawn) appears at
                                   ///< least this far from any robot's body; else it waits
  bool people_interact = true;     ///< people push and avoid each other (repulsion, body forces, no overlap);
                                   ///< false: each minds only robots and walls (a prediction of people at
                                   ///< constant velocity among themselves: tools/studies/score_predictor)
  double cutoff = 2.0;             ///< [m] interactions beyond this are ignored (A e^{-5.7} ~ 0)
  double waypoint_tolerance = 0.5; ///< [m] a waypoint counts as reached this close to its region
  double field_cell = 0.2;         ///< [m] cell of the navigation fields
  double field_clearance = 0.2;    ///< [m] clearance of navigation field cells

  void validate() const;  ///< throws std::invalid_argument naming the bad field
};

/// How a pedestrian continues after the last waypoint of its flow.
enum class FlowMode {
  kLoop,      ///< back to the first waypoint (a circuit)
  kPingPong,  ///< reverse along the route
  kRespawn,   ///< reappear at the first waypoint (source -> sink)
};

struct Flow {
  std::vector<double> waypoints;  ///< x0, y0, x1, y1, ... [m], at least two points
  double spread = 1.0;            ///< [m] radius of each waypoint region
  double weight = 1.0;            ///< share of the pedestrians on this flow
  FlowMode mode = FlowMode::kPingPong;
  std::string name;
};

struct Pedestrian {
  double x = 0, y = 0;    ///< [m]
  double vx = 0, vy = 0;  ///< [m/s]
  double radius = 0.25;   ///< [m]
  double v0 = 1.2;        ///< [m/s] preferred speed
  int flow = 0;           ///< index into the flows; kNoFlow: walks toward (hx, hy) at v0 (a tracked person)
  int target = 1;         ///< waypoint index it walks toward
  int direction = 1;      ///< +1 forward along the route, -1 backward (ping-pong)
  uint32_t id = 0;        ///< stable identity (respawned pedestrians get a new id)
  double hx = 0, hy = 0;  ///< flow == kNoFlow: preferred direction (unit vector, or 0: stand)
  double blocked = 0;     ///< [s] how long it has made less than stuck_speed progress (flow pedestrians)
  double giving_way = 0;  ///< [s] left of giving way (walking back the way it came)
  int track = -1;         ///< a recorded person: index of its track (crowd_replay.h); -1: none
  double track_t = 0;     ///< [s] recorded person (reactive): how far along its track it has come
  static constexpr int kNoFlow = -1;
};

/// A moving disc the crowd reacts to (a robot).
struct Agent {
  double x = 0, y = 0, vx = 0, vy = 0;
  double radius = DiffDriveSettings{}.radius;  ///< [m]
};

class Crowd {
 public:
  /// Places `count` pedestrians on the flows without overlap (with each other, walls
  /// and `keep_clear` discs, e.g. robot start poses). Throws std::invalid_argument with
  /// the reason when a flow is invalid or pedestrians cannot be placed.
  Crowd(const DistanceField& df, const RayCaster& caster, const CrowdSettings& settings,
        std::vector<Flow> flows, int count, uint64_t seed, const std::vector<Agent>& keep_clear = {});

  /// People seen by a robot rather than simulated (rl2::CrowdPredictor): no flows, so each
  /// is taken as flow kNoFlow whatever its flow field says; see setPeople.
  Crowd(const DistanceField& df, const RayCaster& caster, const CrowdSettings& settings,
        const std::vector<Pedestrian>& people);

  /// Replaces the pedestrians with `people` (tracked or hypothesised ones), reacting to the
  /// others, the walls and the agents with the same forces as a simulated crowd. A person with a
  /// flow (0 <= flow < flows().size()) walks that route from waypoint `target` on, in `direction`
  /// (+1 / -1), at v0 > 0; one with Pedestrian::kNoFlow walks toward its intent (hx, hy) at v0
  /// when both are given (v0 > 0, (hx, hy) != 0), else on toward its current heading at its
  /// current speed (a person standing still stays). Ids are given anew. Throws
  /// std::invalid_argument on a non-finite position or velocity, a radius outside (0, 1] m or a
  /// route this crowd does not have.
  void setPeople(const std::vector<Pedestrian>& people);

  /// Recorded people instead of the flows' (crowd_replay.h): the pedestrians are replaced by
  /// the tracks' people present at `start_time` [s] of the recording's clock (and then, each step,
  /// those whose tracks begin), walking in `mode`; nobody appears within respawn_clearance of
  /// `keep_clear` (robots), as for respawning pedestrians. Throws std::invalid_argument for a bad
  /// track or a non-finite start time.
  void setRecording(std::shared_ptr<const std::vector<RecordedTrack>> tracks, ReplayMode mode, double start_time,
                    const std::vector<Agent>& keep_clear = {});
  bool replaying() const { return tracks_ != nullptr; }
  /// ORCA: how many choices so far found no velocity inside every half-plane (the least violation taken).
  long orcaFallbacks() const { return orca_fallbacks_; }
  /// ORCA: how many steps so far were shortened so that two bodies would not overlap.
  long orcaShortened() const { return orca_shortened_; }
  ReplayMode replayMode() const { return replay_mode_; }
  /// [s] the recording's clock (replaying only).
  double replayClock() const { return clock_; }
  /// Recorded tracks not yet begun or waiting for a free spot (replaying only).
  size_t tracksToCome() const { return tracks_ ? tracks_->size() - next_track_ + waiting_.size() : 0; }

  /// The route of this crowd's flows that someone at (x, y) heading (hx, hy) (unit) is most
  /// likely on: the flow and waypoint whose navigation-field direction there is closest to the
  /// heading, and the direction to go on in after it. Returns the cosine between the two (-2,
  /// outputs untouched, when no waypoint's field reaches (x, y)).
  double likeliestRoute(double x, double y, double hx, double hy, int* flow, int* target, int* direction) const;

  /// A copy is an independent crowd in the same state (same RNG state, so it steps exactly as
  /// the original would given the same agents); it shares the navigation fields and refers to the
  /// same distance field and ray caster as the original, so it must not outlive those.
  Crowd(const Crowd&) = default;
  Crowd& operator=(const Crowd&) = default;

  /// Advances by dt [s], reacting to the given agents.
  void step(double dt, const Agent* agents, int n_agents);

  const std::vector<Pedestrian>& pedestrians() const { return peds_; }
  std::vector<Pedestrian>& mutablePedestrians() { return peds_; }
  const std::vector<Flow>& flows() const { return flows_; }
  const CrowdSettings& settings() const { return settings_; }
  /// The unit direction p wants to walk in now (its flow's navigation field toward its
  /// waypoint, or (hx, hy) for a person without a flow; (0, 0): stand). p must belong to
  /// this crowd's flows.
  void desiredDirection(const Pedestrian& p, double* ex, double* ey) const;
  /// Pedestrians as circles (for the lidar), written into `out`.
  void circles(std::vector<Circle>* out) const;
  size_t memoryBytes() const;

 private:
  const NavigationField& field(int flow, int waypoint) const;
  void advanceWaypoint(Pedestrian& p, const Agent* agents, int n_agents);
  /// The give-way rule's own part of a step of dt: p's blocked time and giving-way time are
  /// updated; while giving way its wanted direction (ex, ey) is reversed and v0 scaled.
  void giveWay(Pedestrian& p, double dt, double* ex, double* ey, double* v0) const;
  /// The rule's pair part: `other`, `gap` metres from `yielder` (giving way this step), gives
  /// way with it when queued behind it (blocked, close, wanting to go the same way).
  void queueBehind(int yielder, int other, double gap);
  bool placeOnFlow(Pedestrian& p, int flow, const std::vector<Agent>& keep_clear, int tries);
  bool placeAnywhere(Pedestrian& p, int flow, const std::vector<Agent>& keep_clear, int tries);
  /// No wall within r + 0.05 m, no other pedestrian (but `skip`) within their radii + 0.05 m,
  /// no keep_clear disc within its radius + r + `clear_gap`.
  bool spotIsFree(double x, double y, double r, const Agent* keep_clear, size_t n_keep, double clear_gap,
                  size_t skip) const;
  void sizeGrid();   ///< the spatial hash's cell size and extent (once, from the map)
  void buildGrid();
  /// Calls fn(i, j) once for every pair of pedestrians in the same or adjacent hash
  /// cells (the cell itself and four forward neighbours), in a fixed order.
  template <typename Fn>
  void forEachNearPair(Fn&& fn) const {
    static const int kFwd[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    for (int cy = 0; cy < gh_; ++cy) {
      for (int cx = 0; cx < gw_; ++cx) {
        const int c = cy * gw_ + cx;
        const int b0 = cell_start_[c], b1 = cell_start_[c + 1];
        if (b0 == b1) continue;
        for (int a = b0; a < b1; ++a)
          for (int b = a + 1; b < b1; ++b) fn(cell_items_[a], cell_items_[b]);
        for (const auto& o : kFwd) {
          const int nx = cx + o[0], ny = cy + o[1];
          if (nx < 0 || nx >= gw_ || ny >= gh_) continue;
          const int c2 = ny * gw_ + nx;
          for (int a = b0; a < b1; ++a)
            for (int b = cell_start_[c2]; b < cell_start_[c2 + 1]; ++b) fn(cell_items_[a], cell_items_[b]);
        }
      }
    }
  }
  /// Replaying: advances the clock, lets people in and out and (kReplay) puts everyone where
  /// the recording has them; returns whether the forces are to run this step (kReactive).
  bool replayBegin(double dt, const Agent* agents, int n_agents);
  /// Replaying kReactive: each recorded person's progress along its path after the move.
  void replayEnd();
  /// ORCA's move (CrowdModel::kOrca) after pass 1 left each one's preferred velocity in fx_, fy_.
  void orcaMove(double dt, const Agent* agents, int n_agents);
  /// Adds the person of track k at the clock's time, if its spot is clear of the agents.
  bool admit(size_t k, const Agent* agents, int n_agents);
  /// Moves p by (mx, my) unless that enters or crosses a wall (then slides or stays).
  void moveSafely(Pedestrian& p, double mx, double my, bool adjust_velocity);
  std::vector<int>& fill_scratch() { return fill_; }

  const DistanceField* df_;
  const RayCaster* caster_;
  CrowdSettings settings_;
  std::vector<Flow> flows_;
  std::vector<std::vector<std::shared_ptr<const NavigationField>>> fields_;  // [flow][waypoint], shared by copies
  std::vector<Pedestrian> peds_;
  Rng rng_;
  uint32_t next_id_ = 0;
  // Spatial hash: cells of `cutoff` metres over the map, counting-sorted each step.
  double cell_ = 2.5;
  int gw_ = 0, gh_ = 0;
  double ox_ = 0, oy_ = 0;
  std::vector<int> cell_start_, cell_items_, ped_cell_;
  std::vector<double> fx_, fy_, ex_, ey_;
  std::vector<char> yielding_;  ///< per pedestrian: giving way this step (as pass 1 left it)
  std::vector<double> new_vx_, new_vy_;         ///< ORCA: the velocities chosen this step
  std::vector<double> step_scale_;              ///< ORCA: the part of its chosen step each one takes
  std::vector<std::pair<int, int>> near_pairs_; ///< ORCA: pairs that could touch within this step
  std::vector<std::pair<double, int>> orca_near_;  ///< ORCA: scratch, one person's candidates (squared distance, hash place, then index)
  std::vector<double> orca_xyr_;                   ///< ORCA: scratch, positions and radii in the hash's order (x, y, r)
  std::vector<OrcaPlane> orca_proj_;               ///< ORCA: scratch, the least-violation program's planes
  std::vector<double> orca_lim2_;                 ///< ORCA: [m^2] per person, how far its nearest were last step (grown)
  std::vector<std::pair<int, int>> near_robots_;   ///< ORCA: (person, robot) pairs that could touch this step
  std::vector<OrcaPlane> orca_planes_;             ///< ORCA: scratch, one person's planes (hard ones first)
  long orca_fallbacks_ = 0;                     ///< ORCA: choices with no velocity inside every half-plane
  long orca_shortened_ = 0;                     ///< ORCA: steps cut short so that bodies do not overlap
  std::vector<int> fill_;
  // Replaying (crowd_replay.h): the tracks sorted by t0 (shared by copies), the clock, the next
  // track to begin and those waiting for a free spot.
  std::shared_ptr<const std::vector<RecordedTrack>> tracks_;
  ReplayMode replay_mode_ = ReplayMode::kReplay;
  double clock_ = 0.0;
  size_t next_track_ = 0;
  std::vector<size_t> waiting_;
};

}  // namespace rl2
