#include "garment_prediction/bench/nearest_frame_oracle.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "garment_prediction/core/util/error.h"

namespace gp {

Eigen::VectorXf NearestFrameOracle::descriptor(const BodyFrame& frame) {
  // The heading is the yaw of the pelvis's forward axis (SMPL: +z forward, +y up); its tilt stays, as gravity does.
  const Eigen::Vector3f forward = frame.pelvis_rotation.col(2);
  const Eigen::Matrix3f unturn =
      Eigen::AngleAxisf(-std::atan2(forward.x(), forward.z()), Eigen::Vector3f::UnitY()).toRotationMatrix();
  Eigen::VectorXf d(3 * kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    d.segment<3>(3 * j) = unturn * (frame.joints_m.row(j) - frame.joints_m.row(0)).transpose();
  }
  return d;
}

void NearestFrameOracle::add(const GcnSequence& s) {
  const Eigen::Matrix<float, kNumBetas, 1> betas = s.body.front().betas;
  int body = 0;
  while (body < static_cast<int>(betas_.size()) && betas_[body] != betas) ++body;
  if (body == static_cast<int>(betas_.size())) betas_.push_back(betas);
  for (int t = s.firstScoredFrame(); t < s.frames(); ++t) {
    joints_.push_back(descriptor(s.body[t]));
    body_.push_back(body);
    residual_.push_back(s.residual[t]);
  }
}

NearestFrameOracle loadNearestFrameOracle(const std::string& dir, const GcnDataset& data,
                                          const MultiPrecisionSequence& division) {
  if (data.multiprecision) throw InputError("nearest-frame oracle: needs the original garment's data");
  NearestFrameOracle oracle;
  // One sequence in memory at a time: the kept residuals are a sixth of what a loaded sequence holds.
  for (const DatasetSequenceSpec& spec : loadPlan(dir + "/plan.yaml")) {
    if (!spec.validation) oracle.add(loadGcnSequence(dir + "/" + spec.name + ".h5", spec, data, division));
  }
  if (oracle.numFrames() == 0) throw FileError(dir + "/plan.yaml: no training sequence for the nearest-frame oracle");
  return oracle;
}

void NearestFrameOracle::predict(const BodyFrame& frame, MatrixX3fR& X_out) const {
  if (residual_.empty()) throw InputError("nearest-frame oracle: no training frame added");
  int body = 0;
  float best_body = std::numeric_limits<float>::infinity();
  for (int b = 0; b < static_cast<int>(betas_.size()); ++b) {
    const float d = (betas_[b] - frame.betas).squaredNorm();
    if (d < best_body) best_body = d, body = b;
  }
  const Eigen::VectorXf q = descriptor(frame);
  size_t nearest = 0;
  float best = std::numeric_limits<float>::infinity();
  for (size_t k = 0; k < joints_.size(); ++k) {
    if (body_[k] != body) continue;
    const float d = (joints_[k] - q).squaredNorm();
    if (d < best) best = d, nearest = k;
  }
  positionsFromResidual(frame, residual_[nearest], X_out);
}

}  // namespace gp
