#include "rl2/scan_alignment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace rl2 {

void ScanAlignmentSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("scan alignment: ") + name + " must be positive");
  };
  positive(max_range, "max_range");
  positive(gate, "gate");
  positive(final_gate, "final_gate");
  positive(noise_sigma, "noise_sigma");
  positive(prior_sigma, "prior_sigma");
  positive(prior_sigma_yaw, "prior_sigma_yaw");
  positive(max_shift, "max_shift");
  positive(max_turn, "max_turn");
  if (final_gate > gate) throw std::invalid_argument("scan alignment: final_gate must not exceed gate");
  if (iterations < 1) throw std::invalid_argument("scan alignment: iterations must be >= 1");
  if (min_points < 3) throw std::invalid_argument("scan alignment: min_points must be >= 3");
}

namespace {

// The grid with obstacles and free space swapped: its distance field is the distance from
// inside an obstacle to the nearest free cell.
OccupancyGrid inverted(const OccupancyGrid& g) {
  const ObstaclePolicy policy;
  OccupancyGrid out = g;
  for (auto& v : out.data()) v = policy.isObstacle(v) ? OccupancyGrid::kFree : OccupancyGrid::kOccupied;
  return out;
}

}  // namespace

ScanAlignment::ScanAlignment(const OccupancyGrid& map, const ScanAlignmentSettings& settings)
    : map_(map), inverse_(inverted(map)), outside_(map_), inside_(inverse_), s_(settings) {
  s_.validate();
}

double ScanAlignment::surfaceDistance(double x, double y, double* gx, double* gy) const {
  // Both fields measure between cell centres; a surface (where a ray ends) lies half a cell
  // from each side's centres. Within a cell of the surface the two fields cross linearly.
  const double res = outside_.resolution();
  double ox, oy, ix, iy;
  const double out = outside_.interpolate(x, y, &ox, &oy);
  if (out >= res) {
    *gx = ox, *gy = oy;
    return out - 0.5 * res;
  }
  const double in = inside_.interpolate(x, y, &ix, &iy);
  if (in >= res) {
    *gx = -ix, *gy = -iy;
    return 0.5 * res - in;
  }
  *gx = 0.5 * (ox - ix), *gy = 0.5 * (oy - iy);
  return 0.5 * (out - in);
}

ScanAlignmentResult ScanAlignment::align(const Pose2D& estimate, const float* ranges, const double* angles,
                                         size_t n) const {
  if (!estimate.isFinite()) throw std::invalid_argument("scan alignment: the estimate must be finite");
  ScanAlignmentResult r;
  r.pose = estimate;
  // the points in the robot frame
  std::vector<double> qx, qy;
  qx.reserve(n), qy.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const double range = ranges[i];
    if (!(range > 0.0) || !std::isfinite(range) || range > s_.max_range || !std::isfinite(angles[i])) continue;
    qx.push_back(range * std::cos(angles[i]));
    qy.push_back(range * std::sin(angles[i]));
  }
  // Calls f(d, j) for each point within `gate` of a mapped surface at pose p: d its signed
  // surface distance, j = d d / d (x, y, yaw); returns how many there were.
  auto forPoints = [&](const Pose2D& p, double gate, auto&& f) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    int used = 0;
    for (size_t i = 0; i < qx.size(); ++i) {
      const double rx = c * qx[i] - s * qy[i], ry = s * qx[i] + c * qy[i];
      double gx, gy;
      const double d = surfaceDistance(p.x + rx, p.y + ry, &gx, &gy);
      if (std::fabs(d) > gate || (gx == 0.0 && gy == 0.0)) continue;
      f(d, Eigen::Vector3d(gx, gy, -gx * ry + gy * rx));
      ++used;
    }
    return used;
  };
  // the estimate as a prior, in the data's units (residuals in metres over the lidar's sigma)
  const Eigen::Vector3d prior(std::pow(s_.noise_sigma / s_.prior_sigma, 2), std::pow(s_.noise_sigma / s_.prior_sigma, 2),
                              std::pow(s_.noise_sigma / s_.prior_sigma_yaw, 2));
  Pose2D p = estimate;
  for (int k = 0; k < s_.iterations; ++k) {
    const double gate = s_.iterations == 1 ? s_.final_gate
                                           : s_.gate + (s_.final_gate - s_.gate) * k / static_cast<double>(s_.iterations - 1);
    // normal equations A d = b over (x, y, yaw); the prior alone makes A positive definite
    Eigen::Matrix3d A = prior.asDiagonal();
    Eigen::Vector3d b = -prior.cwiseProduct(Eigen::Vector3d(p.x - estimate.x, p.y - estimate.y, normalizeAngle(p.yaw - estimate.yaw)));
    const int used = forPoints(p, gate, [&](double d, const Eigen::Vector3d& j) {
      A += j * j.transpose();
      b -= j * d;
    });
    if (used < s_.min_points) {
      r.why = "only " + std::to_string(used) + " scan points on mapped surfaces (need " + std::to_string(s_.min_points) + ")";
      return r;
    }
    const Eigen::Vector3d step = A.ldlt().solve(b);
    p.x += step.x(), p.y += step.y(), p.yaw = normalizeAngle(p.yaw + step.z());
  }
  // the points that agree at the end, and how well
  double sum = 0.0;
  r.points = forPoints(p, s_.final_gate, [&](double d, const Eigen::Vector3d&) { sum += d * d; });
  r.rms = r.points > 0 ? std::sqrt(sum / r.points) : 0.0;
  const double shift = std::hypot(p.x - estimate.x, p.y - estimate.y), turn = std::fabs(normalizeAngle(p.yaw - estimate.yaw));
  if (r.points < s_.min_points) {
    r.why = "only " + std::to_string(r.points) + " scan points on mapped surfaces after the fit";
  } else if (shift > s_.max_shift || turn > s_.max_turn) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "the fit moved the estimate %.3f m, %.3f rad: not trusted", shift, turn);
    r.why = buf;
  } else {
    r.ok = true;
    r.pose = p;
  }
  return r;
}

}  // namespace rl2
