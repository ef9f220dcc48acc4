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
