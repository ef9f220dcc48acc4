#include "garment_prediction/core/body/body_primitive.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gp {

double roundConeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                         double rb) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
}

double smoothMin(double d1, double d2, double k) {
  if (k <= 0.0) return std::min(d1, d2);
  const double h = std::max(k - std::abs(d1 - d2), 0.0) / k;
  return std::min(d1, d2) - h * h * k * 0.25;
}

double unionDistance(const std::vector<BodyPrimitive>& primitives, const Eigen::Vector3d& p, double blend_m,
                     double inflate_m) {
  double d = std::numeric_limits<double>::infinity();
  for (const BodyPrimitive& q : primitives) {
    const double di = roundConeDistance(p, q.a_m, q.b_m, q.ra_m + inflate_m, q.rb_m + inflate_m);
    d = std::isinf(d) ? di : smoothMin(d, di, blend_m);
  }
  return d;
}

std::vector<BodyPrimitive> shapedPrimitives(const std::vector<BodyPrimitive>& primitives,
                                            const Eigen::Matrix<double, kNumBetas, 1>& betas) {
  std::vector<BodyPrimitive> out = primitives;
  for (BodyPrimitive& q : out) {
    const Eigen::Matrix<double, 8, 1> d = q.shape_dirs * betas;
    q.a_m += d.segment<3>(0);
    q.b_m += d.segment<3>(3);
    q.ra_m = std::max(1e-4, q.ra_m + d[6]);
    q.rb_m = std::max(1e-4, q.rb_m + d[7]);
  }
  return out;
}

}  // namespace gp
