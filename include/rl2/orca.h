/// @file orca.h
/// @brief Optimal reciprocal collision avoidance (van den Berg, Guy, Lin & Manocha 2011): the
/// half-plane of velocities each of two discs may take so that, if both do, they do not touch
/// within a time horizon, and the velocity closest to a preferred one inside all half-planes and
/// a speed disc (a 2-D linear program; when the half-planes leave nothing, the velocity that
/// violates the worst of them least). Written from the paper; used by the crowd's ORCA model
/// (CrowdModel::kOrca, crowd.h).
#pragma once

#include <cstddef>
#include <vector>

namespace rl2 {

/// The half-plane {v : (v - (px, py)) . (nx, ny) >= 0} (n a unit normal: the allowed side).
struct OrcaPlane {
  double px = 0, py = 0, nx = 0, ny = 1;
};

/// The ORCA half-plane of agent A against B: rel = B's position - A's, vel_a / vel_b their
/// velocities, r the sum of radii, tau [s] the horizon, dt [s] the step (an overlapping pair
/// separates within one step), share: A's part of the avoidance (0.5 reciprocal, 1 against
/// someone who does not take part: a robot, a wall).
OrcaPlane orcaPlane(double rel_x, double rel_y, double vel_ax, double vel_ay, double vel_bx, double vel_by, double r,
                    double tau, double dt, double share);

/// The velocity closest to (pref_x, pref_y) within every plane and |v| <= v_max; when they leave
/// nothing, the one that minimizes the largest violation of the planes from `hard` on while the
/// first `hard` (robots, walls) still hold (if even those leave nothing: of all of them). Returns
/// false in that second case. `scratch` (optional) holds the second case's working planes.
bool orcaVelocity(const std::vector<OrcaPlane>& planes, double v_max, double pref_x, double pref_y, double* vx,
                  double* vy, size_t hard = 0, std::vector<OrcaPlane>* scratch = nullptr);

}  // namespace rl2
