#include "garment_prediction/core/physics/body_projection.h"

#include <cmath>
#include <string>

#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

BodyProjection::BodyProjection(const SmplBody& body, const BodyProjectionConfig& config)
    : body_(body), config_(config), collider_(makeBodyCollider(body)) {
  if (!(config.clearance_m >= 0.0) || !std::isfinite(config.clearance_m) || !(config.reach_m > 0.0) ||
      !std::isfinite(config.reach_m)) {
    throw InputError("body projection: the clearance must be >= 0 and the reach > 0 (got " +
                     std::to_string(config.clearance_m) + " and " + std::to_string(config.reach_m) + " m)");
  }
}

void BodyProjection::pushOut(Eigen::Ref<MatrixX3dR> X, std::vector<char>& pushed, int threads) {
  const double clearance = config_.clearance_m;
  // The points left out are at least the clearance from the body: their queries fail, and they stay.
  collider_->selectNear(X, config_.reach_m, clearance, near_, threads);
  const BodyCollider& collider = *collider_;
  pushed.assign(X.rows(), 0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int j = 0; j < static_cast<int>(X.rows()); ++j) {
    Eigen::Vector3d x = X.row(j).transpose();
    BodyContact contact;
    if (!collider.query(j, x, contact) || contact.pinched || contact.distance_m >= clearance) continue;
    for (int it = 0; it < 4 && contact.distance_m < clearance - 1e-5; ++it) {
      x += (clearance - contact.distance_m) * contact.normal;
      if (!collider.query(j, x, contact) || contact.pinched) break;
    }
    X.row(j) = x.transpose();
    pushed[j] = 1;
  }
}

int BodyProjection::project(const SmplPose& pose, MatrixX3fR& V, int threads) {
  const auto skinning = body_.skeleton(pose).skinning;
  collider_->setPose(skinning);
  collider_->setPose(skinning);  // twice: no surface motion
  const int n = static_cast<int>(V.rows());
  projected_ = V.cast<double>();
  if (subset_.rows() != n) {
    subset_.resize(n, 3);
    again_.reserve(n);
  }
  pushOut(projected_, pushed_, threads);
  // The second round over the vertices the first pushed: the others are where they were, so their candidates and
  // contacts are as they were, and they would not be pushed.
  again_.clear();
  for (int i = 0; i < n; ++i) {
    if (pushed_[i]) again_.push_back(i);
  }
  const int m = static_cast<int>(again_.size());
  for (int k = 0; k < m; ++k) subset_.row(k) = projected_.row(again_[k]);
  pushOut(subset_.topRows(m), pushed_, threads);
  for (int k = 0; k < m; ++k) projected_.row(again_[k]) = subset_.row(k);
  int moved = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVector3f x = projected_.row(i).cast<float>();
    if (x != V.row(i)) {
      V.row(i) = x;
      ++moved;
    }
  }
  return moved;
}

}  // namespace gp
