#include "rl2/orca.h"

#include <algorithm>
#include <cmath>

namespace rl2 {
namespace {

constexpr double kEps = 1e-9;
constexpr int kBisections = 10;  ///< halvings of the least slack: its bracket ends below 1e-3 x its start

/// The point of `plane`'s boundary line closest to the preferred velocity subject to the planes
/// [0, k) and the speed disc; false if none. The line: q + t d, d = (n.y, -n.x).
bool onLine(const std::vector<OrcaPlane>& planes, size_t k, double soft_slack, size_t hard, double v_max, double pref_x,
            double pref_y, double* vx, double* vy) {
  const OrcaPlane& p = planes[k];
  const double slack = k < hard ? 0.0 : soft_slack;
  const double qx = p.px - slack * p.nx, qy = p.py - slack * p.ny;
  const double dx = p.ny, dy = -p.nx;
  // the disc: |q + t d|^2 <= v_max^2
  const double b = qx * dx + qy * dy, c = qx * qx + qy * qy - v_max * v_max;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  double lo = -b - std::sqrt(disc), hi = -b + std::sqrt(disc);
  for (size_t j = 0; j < k; ++j) {
    const OrcaPlane& o = planes[j];
    const double sj = j < hard ? 0.0 : soft_slack;
    const double ox = o.px - sj * o.nx, oy = o.py - sj * o.ny;
    const double denom = dx * o.nx + dy * o.ny;        // (q + t d - o) . n_o >= 0
    const double num = (ox - qx) * o.nx + (oy - qy) * o.ny;
    if (std::fabs(denom) < kEps) {
      if (num > kEps) return false;  // parallel and outside
      continue;
    }
    const double t = num / denom;
    if (denom > 0.0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
    if (lo > hi + kEps) return false;
  }
  const double t = std::clamp((pref_x - qx) * dx + (pref_y - qy) * dy, lo, hi);
  *vx = qx + t * dx;
  *vy = qy + t * dy;
  return true;
}

/// The 2-D program with every plane from `hard` on moved back by `slack` (m/s): incremental, in order.
bool solve(const std::vector<OrcaPlane>& planes, double soft_slack, size_t hard, double v_max, double pref_x,
           double pref_y, double* vx, double* vy) {
  double x = pref_x, y = pref_y;
  const double s = std::sqrt(x * x + y * y);
  if (s > v_max) {
    x *= v_max / s;
    y *= v_max / s;
  }
  for (size_t k = 0; k < planes.size(); ++k) {
    const OrcaPlane& p = planes[k];
    const double slack = k < hard ? 0.0 : soft_slack;
    if ((x - p.px + slack * p.nx) * p.nx + (y - p.py + slack * p.ny) * p.ny >= -kEps) continue;
    if (!onLine(planes, k, soft_slack, hard, v_max, pref_x, pref_y, &x, &y)) return false;
  }
  *vx = x;
  *vy = y;
  return true;
}

}  // namespace

OrcaPlane orcaPlane(double rel_x, double rel_y, double vel_ax, double vel_ay, double vel_bx, double vel_by, double r,
                    double tau, double dt, double share) {
  const double vx = vel_ax - vel_bx, vy = vel_ay - vel_by;  // A relative to B
  const double d2 = rel_x * rel_x + rel_y * rel_y, r2 = r * r;
  double ux, uy, nx, ny;
  auto toCircle = [&](double cx, double cy, double radius) {  // the nearest point of a circle's edge
    const double wx = vx - cx, wy = vy - cy, wl = std::sqrt(wx * wx + wy * wy);
    nx = wl > kEps ? wx / wl : -rel_x / std::max(std::sqrt(d2), kEps);
    ny = wl > kEps ? wy / wl : -rel_y / std::max(std::sqrt(d2), kEps);
    ux = (radius - wl) * nx;
    uy = (radius - wl) * ny;
  };
  if (d2 > r2) {
    // the velocity obstacle: the cone of the directions toward B's disc, its tip cut by the disc
    // of radius r / tau around rel / tau
    const double cx = rel_x / tau, cy = rel_y / tau;
    const double wx = vx - cx, wy = vy - cy, w2 = wx * wx + wy * wy;
    const double dot = wx * rel_x + wy * rel_y;
    if (dot < 0.0 && dot * dot > r2 * w2) {
      toCircle(cx, cy, r / tau);  // nearest to the cut-off disc
    } else {
      const double leg = std::sqrt(d2 - r2);
      double lx, ly;
      if (rel_x * wy - rel_y * wx > 0.0) {  // nearer the left leg (rel turned counter-clockwise)
        lx = (rel_x * leg - rel_y * r) / d2;
        ly = (rel_x * r + rel_y * leg) / d2;
        nx = -ly;
        ny = lx;
      } else {  // the right leg
        lx = (rel_x * leg + rel_y * r) / d2;
        ly = (-rel_x * r + rel_y * leg) / d2;
        nx = ly;
        ny = -lx;
      }
      const double along = vx * lx + vy * ly;
      ux = along * lx - vx;
      uy = along * ly - vy;
    }
  } else {
    toCircle(rel_x / dt, rel_y / dt, r / dt);  // overlapping: apart within the step
  }
  return OrcaPlane{vel_ax + share * ux, vel_ay + share * uy, nx, ny};
}

bool orcaVelocity(const std::vector<OrcaPlane>& planes, double v_max, double pref_x, double pref_y, double* vx,
                  double* vy, size_t hard) {
  hard = std::min(hard, planes.size());
  if (solve(planes, 0.0, hard, v_max, pref_x, pref_y, vx, vy)) return true;
  // Nothing satisfies every plane: the least slack by which the planes from `hard` on must move
  // back to leave something, by bisection. At slack max(p . n) over them standing still
  // satisfies those; if the hard planes leave nothing even then, every plane takes the slack.
  for (const size_t keep : {hard, size_t{0}}) {
    double lo = 0.0, hi = 0.0;
    for (size_t k = keep; k < planes.size(); ++k)
      hi = std::max(hi, planes[k].px * planes[k].nx + planes[k].py * planes[k].ny);
    double bx = 0.0, by = 0.0;
    if (!solve(planes, hi, keep, v_max, pref_x, pref_y, &bx, &by)) continue;
    for (int it = 0; it < kBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      double x, y;
      if (solve(planes, mid, keep, v_max, pref_x, pref_y, &x, &y)) {
        hi = mid;
        bx = x;
        by = y;
      } else {
        lo = mid;
      }
    }
    *vx = bx;
    *vy = by;
    return false;
  }
  *vx = *vy = 0.0;  // (not reached: with every plane soft, standing still satisfies all at slack max(p . n))
  return false;
}

}  // namespace rl2
