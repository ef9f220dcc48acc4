#include "garment_prediction/core/mesh/closest_point.h"

#include <algorithm>

#include <Eigen/Geometry>

namespace gp {

namespace {
/// Parameter t in [0, 1] of the point of segment ab closest to p (0 for a point-like segment).
double segmentParameter(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  return len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
}

/// A triangle without area (coincident corners, or all three on a line): its closest point is on an edge, the
/// nearest of the three.
Eigen::Vector3d closestOnEdges(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const double t_ab = segmentParameter(p, a, b), t_bc = segmentParameter(p, b, c), t_ca = segmentParameter(p, c, a);
  const double d_ab = (a + t_ab * (b - a) - p).squaredNorm(), d_bc = (b + t_bc * (c - b) - p).squaredNorm(),
               d_ca = (c + t_ca * (a - c) - p).squaredNorm();
  if (d_ab <= d_bc && d_ab <= d_ca) return {1 - t_ab, t_ab, 0};
  if (d_bc <= d_ca) return {0, 1 - t_bc, t_bc};
  return {t_ca, 0, 1 - t_ca};
}
}  // namespace

Eigen::Vector3d closestPointBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  // Ericson's regions divide by |ab|^2, |ac|^2, |bc|^2 and |ab x ac|^2 (va + vb + vc): zero, or lost to rounding,
  // when the triangle has no area (a face collapsed by skinning at a closed elbow).
  if (!(ab.cross(ac).squaredNorm() > 1e-12 * ab.squaredNorm() * ac.squaredNorm())) return closestOnEdges(p, a, b, c);
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace gp

namespace gp {

Eigen::Vector2d closestSegmentParameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                         const Eigen::Vector3d& q1) {
  constexpr double kTiny = 1e-30;
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  if (a <= kTiny && e <= kTiny) return {0.0, 0.0};
  if (a <= kTiny) return {0.0, std::clamp(f / e, 0.0, 1.0)};
  const double c = d1.dot(r);
  if (e <= kTiny) return {std::clamp(-c / a, 0.0, 1.0), 0.0};
  const double b = d1.dot(d2), denom = a * e - b * b;
  // Not parallel: the closest point of the infinite lines, clamped to the first segment; parallel: any s (0).
  double s = denom > kTiny * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return {s, t};
}

}  // namespace gp
