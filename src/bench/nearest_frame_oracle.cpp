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
  BodyFrame frame;
  s.bodyFrame(0, frame);
  const Eigen::Matrix<float, kNumBetas, 1> betas = frame.betas;
  int body = 0;
  while (body < static_cast<int>(betas_.size()) && betas_[body] != betas) ++body;
  if (body == static_cast<int>(betas_.size())) betas_.push_back(betas);
  for (int t = s.firstScoredFrame(); t < s.frames(); ++t) {
    s.bodyFrame(t, frame);
    joints_.push_back(descriptor(frame));
    body_.push_back(body);
    residual_.emplace_back();
    s.residual(t, frame, residual_.back());
  }
}

NearestFrameOracle loadNearestFrameOracle(const std::string& dir, const GcnDataset& data,
                                          const MultiPrecisionSequence& division) {
  if (data.multiprecision) throw InputError("nearest-frame oracle: needs the original garment's data");
  NearestFrameOracle oracle;
  // One sequence loaded at a time: the oracle keeps what it reads of each (joints and residuals).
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
