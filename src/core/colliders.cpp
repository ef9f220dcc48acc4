#include "garment_prediction/core/colliders.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gp {

namespace {
/// Round-cone distance in the primitive's rest frame and its gradient.
double coneDistance(const BodyPrimitive& q, const Eigen::Vector3d& p, Eigen::Vector3d& grad) {
  const Eigen::Vector3d ab = q.b_m - q.a_m;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - q.a_m).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d r = p - (q.a_m + t * ab);
  const double n = r.norm();
  grad = n > 1e-12 ? Eigen::Vector3d(r / n) : Eigen::Vector3d::UnitY();
  return n - (q.ra_m + t * (q.rb_m - q.ra_m));
}
}  // namespace

BodyCollider::BodyCollider(std::vector<BodyPrimitive> primitives, double blend_m)
    : primitives_(std::move(primitives)), blend_m_(blend_m) {
  for (auto& T : pose_) T.setIdentity();
  prev_pose_ = pose_;
  pose_inv_ = pose_;
}

void BodyCollider::setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) {
  prev_pose_ = pose_;
  pose_ = skinning;
  for (int j = 0; j < kNumJoints; ++j) pose_inv_[j] = pose_[j].inverse(Eigen::Isometry);
}

void BodyCollider::selectCandidates(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& X,
                                    double radius_m) {
  if (candidates_.rows() != X.rows()) candidates_.resize(X.rows(), 4);
  Eigen::Vector3d g;
  for (int i = 0; i < X.rows(); ++i) {
    std::array<std::pair<double, int>, 4> best;
    best.fill({std::numeric_limits<double>::infinity(), -1});
    const Eigen::Vector3d x = X.row(i).transpose();
    for (size_t k = 0; k < primitives_.size(); ++k) {
      const BodyPrimitive& q = primitives_[k];
      const double d = coneDistance(q, pose_inv_[q.joint] * x, g);
      if (d > radius_m || d >= best[3].first) continue;
      best[3] = {d, static_cast<int>(k)};
      std::sort(best.begin(), best.end());
    }
    for (int k = 0; k < 4; ++k) candidates_(i, k) = best[k].second;
  }
}

bool BodyCollider::query(int i, const Eigen::Vector3d& x, double& distance, Eigen::Vector3d& normal,
                         Eigen::Vector3d& surface_motion) const {
  if (i >= candidates_.rows() || candidates_(i, 0) < 0) return false;
  double d = 0.0;
  Eigen::Vector3d grad = Eigen::Vector3d::Zero();
  double nearest = std::numeric_limits<double>::infinity();
  int nearest_k = -1;
  for (int c = 0; c < 4; ++c) {
    const int k = candidates_(i, c);
    if (k < 0) break;
    const BodyPrimitive& q = primitives_[k];
    Eigen::Vector3d g_local;
    const Eigen::Vector3d p = pose_inv_[q.joint] * x;
    const double dk = coneDistance(q, p, g_local);
    const Eigen::Vector3d gk = pose_[q.joint].linear() * g_local;
    if (dk < nearest) {
      nearest = dk;
      nearest_k = k;
    }
    if (c == 0) {
      d = dk;
      grad = gk;
      continue;
    }
    // Smooth minimum (as in unionDistance) and its gradient: weights 1 - h/2 on the smaller, h/2 on the other.
    const double h = blend_m_ > 0 ? std::max(blend_m_ - std::abs(d - dk), 0.0) / blend_m_ : 0.0;
    const bool d_smaller = d < dk;
    const double w_small = 1.0 - 0.5 * h, w_big = 0.5 * h;
    grad = d_smaller ? Eigen::Vector3d(w_small * grad + w_big * gk) : Eigen::Vector3d(w_small * gk + w_big * grad);
    d = std::min(d, dk) - h * h * blend_m_ * 0.25;
  }
  distance = d;
  const double gn = grad.norm();
  normal = gn > 1e-12 ? Eigen::Vector3d(grad / gn) : Eigen::Vector3d::UnitY();
  const int j = primitives_[nearest_k].joint;
  surface_motion = x - prev_pose_[j] * (pose_inv_[j] * x);
  return true;
}

}  // namespace gp
