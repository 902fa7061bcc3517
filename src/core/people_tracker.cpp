#include "rl2/people_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include <Eigen/Dense>

namespace rl2 {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("people tracker: " + what); }

constexpr double kPi = 3.14159265358979323846;
constexpr double kAlignScale = 0.05;  ///< [m] the alignment's robust (Cauchy) residual scale

/// A body's centre from the mean (mx, my) of the points the lidar at (ox, oy) sees on it:
/// `radius` * pi / 4 behind it, away from the lidar (the mean depth of a half circle seen from afar).
void centreBehind(double mx, double my, double ox, double oy, double radius, double* cx, double* cy) {
  const double ux = mx - ox, uy = my - oy, ul = std::hypot(ux, uy);
  const double back = ul > 1e-9 ? radius * kPi / 4.0 / ul : 0.0;
  *cx = mx + ux * back;
  *cy = my + uy * back;
}

}  // namespace

std::vector<double> fitBodies(const std::vector<double>& px, const std::vector<double>& py, double ox, double oy,
                              double radius, double span, double split_cost, double sigma, int min_points) {
  if (px.size() != py.size()) bad("fitBodies: px and py differ in length");
  const size_t m = px.size();
  std::vector<double> out;
  if (m == 0) return out;
  const double cap2 = 9.0;  // a point's misfit is capped at (3 sigma)^2 / sigma^2
  std::vector<double> sx(m + 1, 0.0), sy(m + 1, 0.0);  // prefix sums, for the runs' means
  for (size_t i = 0; i < m; ++i) {
    sx[i + 1] = sx[i] + px[i];
    sy[i + 1] = sy[i] + py[i];
  }
  // the run [i, j)'s circle (Gauss-Newton from the run's mean pushed back from the origin):
  // its centre and misfit
  auto fit = [&](size_t i, size_t j, double* cx, double* cy) {
    const double n = static_cast<double>(j - i);
    const double mx = (sx[j] - sx[i]) / n, my = (sy[j] - sy[i]) / n;
    double x, y;
    centreBehind(mx, my, ox, oy, radius, &x, &y);
    if (j - i >= 2) {
      for (int it = 0; it < 3; ++it) {
        double h00 = 1e-9, h01 = 0, h11 = 1e-9, g0 = 0, g1 = 0;
        for (size_t k = i; k < j; ++k) {
          const double dx = x - px[k], dy = y - py[k], d = std::hypot(dx, dy) + 1e-12;
          const double r = d - radius, jx = dx / d, jy = dy / d;
          h00 += jx * jx;
          h01 += jx * jy;
          h11 += jy * jy;
          g0 += jx * r;
          g1 += jy * r;
        }
        const double det = h00 * h11 - h01 * h01;
        if (!(det > 1e-12)) break;
        x -= (h11 * g0 - h01 * g1) / det;
        y -= (h00 * g1 - h01 * g0) / det;
      }
      // a centre in front of the points (the arc's other solution) or off: the pushed-back mean
      if (!std::isfinite(x) || !std::isfinite(y) || std::hypot(x - ox, y - oy) < std::hypot(mx - ox, my - oy) ||
          std::hypot(x - mx, y - my) > 2.0 * radius) {
        centreBehind(mx, my, ox, oy, radius, &x, &y);
      }
    }
    double cost = 0.0;
    for (size_t k = i; k < j; ++k) {
      const double r = (std::hypot(x - px[k], y - py[k]) - radius) / sigma;
      cost += std::min(r * r, cap2);
    }
    *cx = x;
    *cy = y;
    return cost;
  };
  std::vector<double> best(m + 1, std::numeric_limits<double>::infinity()), bx(m + 1), by(m + 1);
  std::vector<size_t> from(m + 1, 0);
  best[0] = 0.0;
  for (size_t j = 1; j <= m; ++j) {
    for (size_t i = j; i-- > 0;) {
      if (std::hypot(px[j - 1] - px[i], py[j - 1] - py[i]) > span) break;
      if (!(best[i] + split_cost < best[j])) continue;  // cannot win even with a perfect fit
      double cx, cy;
      const double v = best[i] + fit(i, j, &cx, &cy) + split_cost;
      if (v < best[j]) {
        best[j] = v;
        from[j] = i;
        bx[j] = cx;
        by[j] = cy;
      }
    }
  }
  for (size_t j = m; j > 0; j = from[j]) {
    if (static_cast<int>(j - from[j]) < min_points) continue;
    out.push_back(bx[j]);
    out.push_back(by[j]);
  }
  return out;
}

void PeopleTrackerSettings::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) bad(std::string(name) + " must be positive");
  };
  if (!(static_margin >= 0.0) || !std::isfinite(static_margin)) bad("static_margin must be >= 0");
  positive(segment_gap, "segment_gap");
  positive(max_width, "max_width");
  positive(radius, "radius");
  positive(gate, "gate");
  positive(max_speed, "max_speed");
  if (!(coast >= 0.0) || !std::isfinite(coast)) bad("coast must be >= 0");
  if (!(alpha > 0.0 && alpha <= 1.0)) bad("alpha must be in (0, 1]");
  if (!(beta >= 0.0 && beta <= 1.0)) bad("beta must be in [0, 1]");
  if (min_points < 1) bad("min_points must be >= 1");
  if (!(align_yaw >= 0.0) || !std::isfinite(align_yaw)) bad("align_yaw must be >= 0");
  if (!(align_xy >= 0.0) || !std::isfinite(align_xy)) bad("align_xy must be >= 0");
  if (align_iterations < 0) bad("align_iterations must be >= 0");
  if (align_points < 1) bad("align_points must be >= 1");
  positive(body_span, "body_span");
  if (!(split_cost >= 0.0) || !std::isfinite(split_cost)) bad("split_cost must be >= 0");
  positive(range_sigma, "range_sigma");
}

PeopleTracker::PeopleTracker(std::shared_ptr<const OccupancyGrid> grid, const PeopleTrackerSettings& settings)
    : grid_(grid ? std::move(grid) : throw std::invalid_argument("people tracker: no map")), df_(*grid_), s_(settings) {
  s_.validate();
}

Pose2D PeopleTracker::align(const Pose2D& pose) const {
  // Gauss-Newton on the end points' distances to the obstacles' faces (half a cell from the
  // cells' centres, between which the field is interpolated with its gradient); points
  // farther than twice the static margin from every face are not the map's (people) and do
  // not take part. At most align_points end points, evenly spread over the scan.
  const double cap = 2.0 * s_.static_margin, face = 0.5 * df_.resolution();
  const size_t stride = std::max<size_t>(1, (lx_.size() + s_.align_points - 1) / s_.align_points);
  auto cost = [&](const Pose2D& p) {  // the truncated misfit of a pose
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    double sum = 0.0, gx, gy;
    for (size_t i = 0; i < lx_.size(); i += stride) {
      const double d = df_.interpolate(p.x + c * lx_[i] - s * ly_[i], p.y + s * lx_[i] + c * ly_[i], &gx, &gy);
      sum += std::min(std::abs(d - face), cap);
    }
    return sum;
  };
  Pose2D p = pose;
  for (int it = 0; it < s_.align_iterations; ++it) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    int used = 0;
    for (size_t i = 0; i < lx_.size(); i += stride) {
      const double rx = c * lx_[i] - s * ly_[i], ry = s * lx_[i] + c * ly_[i];  // the point, rotated
      double gx, gy;
      const double r = df_.interpolate(p.x + rx, p.y + ry, &gx, &gy) - face;
      if (std::abs(r) > cap || (gx == 0.0 && gy == 0.0)) continue;
      const double wgt = 1.0 / (1.0 + (r / kAlignScale) * (r / kAlignScale));  // Cauchy: far points count less
      const Eigen::Vector3d j(gx, gy, -gx * ry + gy * rx);  // d r / d (x, y, yaw)
      h += wgt * j * j.transpose();
      g += wgt * j * r;
      ++used;
    }
    if (used < 3) break;
    h.diagonal() += Eigen::Vector3d(1e-3, 1e-3, 1e-3 * 25.0) * used;  // damping: a step along an unseen axis stays small
    const Eigen::Vector3d step = -h.ldlt().solve(g);
    if (!step.allFinite()) break;
    p.x = std::clamp(p.x + step.x(), pose.x - s_.align_xy, pose.x + s_.align_xy);
    p.y = std::clamp(p.y + step.y(), pose.y - s_.align_xy, pose.y + s_.align_xy);
    p.yaw = std::clamp(p.yaw + step.z(), pose.yaw - s_.align_yaw, pose.yaw + s_.align_yaw);
    if (std::abs(step.x()) + std::abs(step.y()) < 1e-3 && std::abs(step.z()) < 2e-4) break;
  }
  return cost(p) < cost(pose) ? p : pose;  // the estimate stands unless the aligned pose fits better
}

void PeopleTracker::reset() {
  tracks_.clear();
  detections_.clear();
  last_t_ = -1e300;
}

void PeopleTracker::update(double t, const Pose2D& pose, const float* ranges, size_t n, double angle_min,
                           double angle_increment, double range_min, double range_max) {
  if (!std::isfinite(t) || !std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.yaw))
    bad("time and pose must be finite");
  if (t < last_t_) bad("scans must come in time order");
  if (n == 0 || ranges == nullptr || !std::isfinite(angle_min) || !std::isfinite(angle_increment) ||
      !(range_max > range_min))
    bad("bad scan layout");

  // 1. The scan's end points, the pose aligned to the map with them, then person points in
  // beam order, and segments of them.
  lx_.clear();
  ly_.clear();
  beam_.clear();
  for (size_t i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!(std::isfinite(r) && r > range_min && r < range_max)) continue;
    const double a = angle_min + static_cast<double>(i) * angle_increment;
    lx_.push_back(r * std::cos(a));
    ly_.push_back(r * std::sin(a));
    beam_.push_back(i);
  }
  aligned_ = s_.align_iterations > 0 && (s_.align_yaw > 0.0 || s_.align_xy > 0.0) && !lx_.empty() ? align(pose) : pose;
  detections_.clear();
  std::vector<double> px, py;  // the current segment's points
  auto flush = [&]() {
    const size_t m = px.size();
    if (static_cast<int>(m) >= s_.min_points) {  // fewer: noise, a pole's edge
      if (s_.fit_bodies) {
        const auto bodies = fitBodies(px, py, aligned_.x, aligned_.y, s_.radius, s_.body_span, s_.split_cost,
                                      s_.range_sigma, s_.min_points);
        detections_.insert(detections_.end(), bodies.begin(), bodies.end());
      } else {  // wide segments in equal parts, each part's mean pushed back
        const double width = std::hypot(px.back() - px.front(), py.back() - py.front());
        const size_t parts = std::max<size_t>(1, static_cast<size_t>(std::ceil(width / s_.max_width)));
        for (size_t k = 0; k < parts; ++k) {
          const size_t a = k * m / parts, b = (k + 1) * m / parts;
          if (b <= a) continue;
          double mx = 0, my = 0;
          for (size_t i = a; i < b; ++i) {
            mx += px[i];
            my += py[i];
          }
          double cx, cy;
          centreBehind(mx / static_cast<double>(b - a), my / static_cast<double>(b - a), aligned_.x, aligned_.y,
                       s_.radius, &cx, &cy);
          detections_.push_back(cx);
          detections_.push_back(cy);
        }
      }
    }
    px.clear();
    py.clear();
  };
  const Pose2D& p0 = aligned_;
  const double c = std::cos(p0.yaw), s = std::sin(p0.yaw);
  size_t next = 0;  // the next valid beam
  for (size_t i = 0; i < n; ++i) {
    bool person = false;
    double x = 0, y = 0;
    if (next < beam_.size() && beam_[next] == i) {
      x = p0.x + c * lx_[next] - s * ly_[next];
      y = p0.y + s * lx_[next] + c * ly_[next];
      ++next;
      person = df_.at(x, y) > s_.static_margin;
    }
    if (!person) {
      flush();
      continue;
    }
    if (!px.empty() && std::hypot(x - px.back(), y - py.back()) > s_.segment_gap) flush();
    px.push_back(x);
    py.push_back(y);
  }
  flush();

  // 2. Drop tracks unseen for too long; match the rest (predicted to t) to the detections.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const TrackedPerson& tr) { return t - tr.stamp > s_.coast; }),
                tracks_.end());
  const size_t nd = detections_.size() / 2, nt = tracks_.size();
  std::vector<std::tuple<double, size_t, size_t>> pairs;
  for (size_t j = 0; j < nt; ++j) {
    const TrackedPerson& tr = tracks_[j];
    const double dt = t - tr.stamp, ex = tr.x + tr.vx * dt, ey = tr.y + tr.vy * dt;
    for (size_t k = 0; k < nd; ++k) {
      const double d = std::hypot(detections_[2 * k] - ex, detections_[2 * k + 1] - ey);
      if (d <= s_.gate) pairs.emplace_back(d, j, k);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> track_used(nt, 0), det_used(nd, 0);
  for (const auto& [d, j, k] : pairs) {
    if (track_used[j] || det_used[k]) continue;
    track_used[j] = det_used[k] = 1;
    TrackedPerson& tr = tracks_[j];
    const double dt = t - tr.stamp;
    const double ex = tr.x + tr.vx * dt, ey = tr.y + tr.vy * dt;
    const double rx = detections_[2 * k] - ex, ry = detections_[2 * k + 1] - ey;
    tr.x = ex + s_.alpha * rx;
    tr.y = ey + s_.alpha * ry;
    if (dt > 1e-9) {
      if (tr.hits == 1) {  // second sighting: the first velocity estimate
        tr.vx = rx / dt;
        tr.vy = ry / dt;
      } else {
        tr.vx += s_.beta / dt * rx;
        tr.vy += s_.beta / dt * ry;
      }
      const double sp = std::hypot(tr.vx, tr.vy);
      if (sp > s_.max_speed) {
        tr.vx *= s_.max_speed / sp;
        tr.vy *= s_.max_speed / sp;
      }
    }
    tr.stamp = t;
    ++tr.hits;
  }
  for (size_t k = 0; k < nd; ++k) {
    if (det_used[k]) continue;
    TrackedPerson tr;
    tr.id = next_id_++;
    tr.x = detections_[2 * k];
    tr.y = detections_[2 * k + 1];
    tr.stamp = t;
    tr.hits = 1;
    tracks_.push_back(tr);
  }
  last_t_ = t;
}

std::vector<Pedestrian> PeopleTracker::people(double t) const {
  std::vector<Pedestrian> out;
  out.reserve(tracks_.size());
  for (const TrackedPerson& tr : tracks_) {
    Pedestrian p;
    const double dt = std::max(0.0, t - tr.stamp);
    p.x = tr.x + tr.vx * dt;
    p.y = tr.y + tr.vy * dt;
    p.vx = tr.vx;
    p.vy = tr.vy;
    p.radius = s_.radius;
    p.id = tr.id;
    out.push_back(p);
  }
  return out;
}

}  // namespace rl2
