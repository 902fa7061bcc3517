#include "rl2/orca.h"

#include <algorithm>
#include <cmath>

namespace rl2 {
namespace {

constexpr double kEps = 1e-9;

/// How far v lies outside `p` (<= 0 inside).
double violation(const OrcaPlane& p, double x, double y) { return -((x - p.px) * p.nx + (y - p.py) * p.ny); }

/// The point of `planes[k]`'s boundary line within the planes [0, k) and the speed disc that is
/// closest to (ox, oy), or with `along` the farthest along the unit direction (ox, oy); false if
/// the line has no such point. The line: q + t d, d = (n.y, -n.x).
bool onLine(const OrcaPlane* planes, size_t k, double v_max, double ox, double oy, bool along, double* vx,
            double* vy) {
  const OrcaPlane& p = planes[k];
  const double qx = p.px, qy = p.py, dx = p.ny, dy = -p.nx;
  // the disc: |q + t d|^2 <= v_max^2
  const double b = qx * dx + qy * dy, c = qx * qx + qy * qy - v_max * v_max;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  double lo = -b - root, hi = -b + root;
  for (size_t j = 0; j < k; ++j) {
    const OrcaPlane& o = planes[j];
    const double denom = dx * o.nx + dy * o.ny;  // (q + t d - o) . n_o >= 0
    const double num = (o.px - qx) * o.nx + (o.py - qy) * o.ny;
    if (std::fabs(denom) < kEps) {
      if (num > kEps) return false;  // parallel and outside
      continue;
    }
    const double t = num / denom;
    if (denom > 0.0) lo = std::max(lo, t);
    else hi = std::min(hi, t);
    if (lo > hi + kEps) return false;
  }
  const double t = along ? (ox * dx + oy * dy > 0.0 ? hi : lo) : std::clamp((ox - qx) * dx + (oy - qy) * dy, lo, hi);
  *vx = qx + t * dx;
  *vy = qy + t * dy;
  return true;
}

/// The 2-D program over planes [0, n) and the speed disc, incremental in order: the velocity closest
/// to (ox, oy), or with `along` the farthest along the unit (ox, oy). Returns n when it holds, else
/// the first plane that left nothing ((vx, vy) then holds the planes before it).
size_t program2(const OrcaPlane* planes, size_t n, double v_max, double ox, double oy, bool along, double* vx,
                double* vy) {
  double x, y;
  if (along) {
    x = v_max * ox;
    y = v_max * oy;
  } else {
    x = ox;
    y = oy;
    const double s = std::sqrt(x * x + y * y);
    if (s > v_max) {
      x *= v_max / s;
      y *= v_max / s;
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const OrcaPlane& p = planes[k];
    if (violation(p, x, y) <= kEps) continue;
    double nx, ny;
    if (!onLine(planes, k, v_max, ox, oy, along, &nx, &ny)) {
      *vx = x;
      *vy = y;
      return k;
    }
    x = nx;
    y = ny;
  }
  *vx = x;
  *vy = y;
  return n;
}

/// The least-violation program (the 3-D one, solved plane by plane as in RVO2): from `begin` on, with
/// (vx, vy) holding the planes before it, the velocity in the disc that minimizes the largest violation of
/// the planes [keep, n) while the planes [0, keep) hold. Each plane i violated more than the worst so
/// far becomes tight: the others then bound how much more than i they may be violated (a half-plane
/// each, v . (n_j - n_i) >= p_j . n_j - p_i . n_i), and the velocity goes as far into i as they allow.
void leastViolation(const std::vector<OrcaPlane>& planes, size_t keep, size_t begin, double v_max,
                    std::vector<OrcaPlane>* proj, double* vx, double* vy) {
  double worst = 0.0;
  for (size_t i = begin; i < planes.size(); ++i) {
    const OrcaPlane& pi = planes[i];
    if (violation(pi, *vx, *vy) <= worst + kEps) continue;
    proj->assign(planes.begin(), planes.begin() + static_cast<std::ptrdiff_t>(keep));
    const double ci = pi.px * pi.nx + pi.py * pi.ny;
    for (size_t j = keep; j < i; ++j) {
      const OrcaPlane& pj = planes[j];
      const double mx = pj.nx - pi.nx, my = pj.ny - pi.ny, len2 = mx * mx + my * my;
      if (len2 < kEps * kEps) continue;  // the same normal: j stays less violated than i along i's edge
      const double len = std::sqrt(len2), c = (pj.px * pj.nx + pj.py * pj.ny - ci) / len;
      proj->push_back(OrcaPlane{c * mx / len, c * my / len, mx / len, my / len});
    }
    double x, y;
    if (program2(proj->data(), proj->size(), v_max, pi.nx, pi.ny, true, &x, &y) == proj->size()) {
      *vx = x;  // (else, by rounding only: the last answer stands, as RVO2 keeps it)
      *vy = y;
    }
    worst = violation(pi, *vx, *vy);
  }
}

}  // namespace

OrcaPlane orcaPlane(double rel_x, double rel_y, double vel_ax, double vel_ay, double vel_bx, double vel_by, double r,
                    double tau, double dt, double share) {
  const double vx = vel_ax - vel_bx, vy = vel_ay - vel_by;  // A relative to B
  const double d2 = rel_x * rel_x + rel_y * rel_y, r2 = r * r;
  double ux, uy, nx, ny;
  auto toCircle = [&](double cx, double cy, double radius) {  // the nearest point of a circle's edge
    const double wx = vx - cx, wy = vy - cy, wl = std::sqrt(wx * wx + wy * wy);
    if (wl > kEps) {
      nx = wx / wl;
      ny = wy / wl;
    } else {
      const double d = std::max(std::sqrt(d2), kEps);
      nx = -rel_x / d;
      ny = -rel_y / d;
    }
    ux = (radius - wl) * nx;
    uy = (radius - wl) * ny;
  };
  if (d2 > r2) {
    // the velocity obstacle: the cone of the directions toward B's disc, its tip cut by the disc
    // of radius r / tau around rel / tau
    const double inv_tau = 1.0 / tau;
    const double cx = rel_x * inv_tau, cy = rel_y * inv_tau;
    const double wx = vx - cx, wy = vy - cy, w2 = wx * wx + wy * wy;
    const double dot = wx * rel_x + wy * rel_y;
    if (dot < 0.0 && dot * dot > r2 * w2) {
      toCircle(cx, cy, r * inv_tau);  // nearest to the cut-off disc
    } else {
      const double leg = std::sqrt(d2 - r2), inv_d2 = 1.0 / d2;
      double lx, ly;
      if (rel_x * wy - rel_y * wx > 0.0) {  // nearer the left leg (rel turned counter-clockwise)
        lx = (rel_x * leg - rel_y * r) * inv_d2;
        ly = (rel_x * r + rel_y * leg) * inv_d2;
        nx = -ly;
        ny = lx;
      } else {  // the right leg
        lx = (rel_x * leg + rel_y * r) * inv_d2;
        ly = (-rel_x * r + rel_y * leg) * inv_d2;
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
                  double* vy, size_t hard, std::vector<OrcaPlane>* scratch) {
  hard = std::min(hard, planes.size());
  const size_t fail = program2(planes.data(), planes.size(), v_max, pref_x, pref_y, false, vx, vy);
  if (fail == planes.size()) return true;
  // Nothing satisfies every plane. If the hard ones alone leave nothing (the program failed among
  // them), every plane is soft.
  std::vector<OrcaPlane> local;
  leastViolation(planes, fail < hard ? 0 : hard, fail, v_max, scratch ? scratch : &local, vx, vy);
  return false;
}

}  // namespace rl2
