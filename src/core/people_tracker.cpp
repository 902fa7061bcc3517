#include "rl2/people_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace rl2 {
namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("people tracker: " + what); }

constexpr double kPi = 3.14159265358979323846;

}  // namespace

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
  if (align_yaw > 0.0) positive(align_yaw_step, "align_yaw_step");
  if (align_xy > 0.0) positive(align_xy_step, "align_xy_step");
  if (align_points < 1) bad("align_points must be >= 1");
}

PeopleTracker::PeopleTracker(std::shared_ptr<const OccupancyGrid> grid, const PeopleTrackerSettings& settings)
    : grid_(grid ? std::move(grid) : throw std::invalid_argument("people tracker: no map")), df_(*grid_), s_(settings) {
  s_.validate();
}

Pose2D PeopleTracker::align(const Pose2D& pose) const {
  // each end point's distance to the obstacles' faces (half a cell from the cells' centres,
  // between which the field is interpolated), counted up to twice the static margin; at most
  // align_points end points, evenly spread over the scan
  const double cap = 2.0 * s_.static_margin, face = 0.5 * df_.resolution();
  const size_t stride = std::max<size_t>(1, (lx_.size() + s_.align_points - 1) / s_.align_points);
  auto cost = [&](double x, double y, double yaw) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    double sum = 0.0, gx, gy;
    for (size_t i = 0; i < lx_.size(); i += stride) {
      const double d = df_.interpolate(x + c * lx_[i] - s * ly_[i], y + s * lx_[i] + c * ly_[i], &gx, &gy);
      sum += std::min(std::abs(d - face), cap);
    }
    return sum;
  };
  Pose2D best = pose;
  double best_cost = cost(pose.x, pose.y, pose.yaw);
  auto tryPose = [&](double x, double y, double yaw) {  // an offset replaces the best only where it fits strictly better
    const double c = cost(x, y, yaw);
    if (c < best_cost) {
      best_cost = c;
      best = Pose2D{x, y, yaw};
    }
  };
  // heading first (a heading error moves far points most), then position at that heading,
  // each over its range on a grid of twice its step, then one step around the best; then the
  // heading once more, two steps either way
  if (s_.align_yaw > 0.0) {
    const int k = static_cast<int>(std::floor(s_.align_yaw / (2 * s_.align_yaw_step) + 1e-9));
    const Pose2D c0 = best;
    for (int i = -k; i <= k; ++i) {
      if (i != 0) tryPose(c0.x, c0.y, c0.yaw + 2 * i * s_.align_yaw_step);
    }
    const Pose2D c1 = best;
    for (int i : {-1, 1}) tryPose(c1.x, c1.y, c1.yaw + i * s_.align_yaw_step);
  }
  if (s_.align_xy > 0.0) {
    const int k = static_cast<int>(std::floor(s_.align_xy / (2 * s_.align_xy_step) + 1e-9));
    const double h = 2 * s_.align_xy_step;
    const Pose2D c0 = best;
    for (int i = -k; i <= k; ++i) {
      for (int j = -k; j <= k; ++j) {
        if (i != 0 || j != 0) tryPose(c0.x + i * h, c0.y + j * h, c0.yaw);
      }
    }
    const Pose2D c1 = best;
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        if (i != 0 || j != 0) tryPose(c1.x + i * s_.align_xy_step, c1.y + j * s_.align_xy_step, c1.yaw);
      }
    }
  }
  if (s_.align_yaw > 0.0) {  // the heading again, at the new position
    const Pose2D c2 = best;
    for (int i : {-2, -1, 1, 2}) tryPose(c2.x, c2.y, c2.yaw + i * s_.align_yaw_step);
  }
  return best;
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
  aligned_ = (s_.align_yaw > 0.0 || s_.align_xy > 0.0) && !lx_.empty() ? align(pose) : pose;
  detections_.clear();
  std::vector<double> px, py;  // the current segment's points
  auto flush = [&]() {
    const size_t m = px.size();
    if (static_cast<int>(m) >= s_.min_points) {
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
        mx /= static_cast<double>(b - a);
        my /= static_cast<double>(b - a);
        const double ux = mx - aligned_.x, uy = my - aligned_.y, ul = std::hypot(ux, uy);
        const double back = ul > 1e-9 ? s_.radius * kPi / 4.0 / ul : 0.0;
        detections_.push_back(mx + ux * back);
        detections_.push_back(my + uy * back);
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
