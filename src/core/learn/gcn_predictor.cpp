#include "garment_prediction/core/learn/gcn_predictor.h"

#include <utility>

namespace gp {

GcnPredictor::GcnPredictor(std::shared_ptr<const GcnModel> model, const SmplBody& body, const GcnPredictorConfig& config)
    : model_(std::move(model)), config_(config), skinner_(body, model_->garment_rest), workspace_(*model_) {
  rest_relative_ = restRelativeToPelvis(skinner_);
  const int n = numVertices();
  r_cur_.setZero(n, 3);
  r_prev_.setZero(n, 3);
  delta_r_.setZero(n, 3);
  X_garment_.resize(n, kGcnGarmentFeatures);
  X_joint_.resize(kNumJoints, kGcnJointFeatures);
}

void GcnPredictor::reset(const SmplPose& pose) {
  makeBodyFrame(skinner_, pose, frames_[1]);
  frames_[0] = frames_[1];
  r_cur_.setZero();
  r_prev_.setZero();
  has_state_ = true;
}

void GcnPredictor::refreshShape(const SmplPose& pose) {
  skinner_.refreshShape();
  reset(pose);
}

bool GcnPredictor::step(const SmplPose& pose, MatrixX3fR& V_out) {
  if (!has_state_) reset(pose);
  makeBodyFrame(skinner_, pose, frames_[2]);
  const int n = numVertices();
  garmentFeatures(frames_[0], frames_[1], frames_[2], r_cur_, r_prev_, rest_relative_, model_->fps, X_garment_.data(),
                  0, n);
  jointFeatures(frames_[0], frames_[1], frames_[2], model_->fps, X_joint_.data());
  gcnForward(*model_, X_garment_.data(), X_joint_.data(), workspace_, delta_r_.data(), config_.threads);
  r_prev_.swap(r_cur_);
  advanceState(*model_, r_prev_, delta_r_, r_cur_);
  const float limit2 = static_cast<float>(config_.max_residual_m * config_.max_residual_m);
  // NaN fails every comparison, so "not below the limit" catches it too.
  const bool ok = (r_cur_.rowwise().squaredNorm().array() < limit2).all();
  if (!ok) {
    r_cur_.setZero();
    r_prev_.setZero();
  }
  positionsFromResidual(frames_[2], r_cur_, V_out);
  // Shift the window: t+1 becomes t. Swapping keeps every buffer's allocation.
  std::swap(frames_[0], frames_[1]);
  std::swap(frames_[1], frames_[2]);
  return ok;
}

}  // namespace gp
