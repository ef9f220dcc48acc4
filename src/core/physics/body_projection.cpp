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

int BodyProjection::project(const SmplPose& pose, MatrixX3fR& V, int threads) {
  const auto skinning = body_.skeleton(pose).skinning;
  collider_->setPose(skinning);
  collider_->setPose(skinning);  // twice: no surface motion
  projected_ = V.cast<double>();
  const double clearance = config_.clearance_m;
  const BodyCollider& collider = *collider_;
  const int n = static_cast<int>(V.rows());
  for (int round = 0; round < 2; ++round) {
    collider_->selectCandidates(projected_, config_.reach_m, threads);
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d x = projected_.row(i).transpose();
      BodyContact contact;
      if (!collider.query(i, x, contact) || contact.pinched || contact.distance_m >= clearance) continue;
      for (int it = 0; it < 4 && contact.distance_m < clearance - 1e-5; ++it) {
        x += (clearance - contact.distance_m) * contact.normal;
        if (!collider.query(i, x, contact) || contact.pinched) break;
      }
      projected_.row(i) = x.transpose();
    }
  }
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
