#include "garment_prediction/core/learn/gcn/gcn_predictor.h"

#include <chrono>
#include <utility>


namespace gp {

GcnPredictor::GcnPredictor(std::shared_ptr<const GcnModel> model, const SmplBody& body, const GcnPredictorConfig& config)
    : model_(std::move(model)), config_(config), skinner_(body, model_->garment_rest), workspace_(*model_),
      thread_choice_(config.threads, config.adapt_threads) {
  rest_relative_ = restRelativeToPelvis(body.model(), model_->garment_rest);
  const int n = numVertices();
  r_cur_.setZero(n, 3);
  r_prev_.setZero(n, 3);
  delta_r_.setZero(n, 3);
  X_garment_.resize(n, kGcnGarmentFeatures);
  X_joint_.resize(kNumJoints, kGcnJointFeatures);
  const std::vector<int>& lags = model_->config.history_lags;
  // Reused only by a model blind to its state: it reads no state channel (their scale is 0, as training leaves a
  // model without a state input) and predicts r itself, not its change. The step into t + 1 reads frames t - 1, t
  // and t + 1 and the lags' joints: all the same pose once it came the last max(3, longest lag + 1) steps.
  const bool stateless = !model_->config.delta_output && model_->garment_scale.head(6).isZero(0.0f);
  still_after_ = config_.reuse_still && stateless ? std::max(3, lags.empty() ? 0 : lags.back() + 1) : -1;
  if (!lags.empty()) {
    past_joints_.resize(lags.back());
    X_history_.resize(gcnHistoryInputs(model_->config));
    history_frames_.resize(lags.size());
  }
  makeShapeParts();
}

void GcnPredictor::makeShapeParts() {
  if (config_.body_clearance_m >= 0) {
    BodyProjectionConfig c;
    c.clearance_m = config_.body_clearance_m;
    projection_ = std::make_unique<BodyProjection>(skinner_.body(), c);
  }
  if (config_.open_limbs && model_->limbs.any()) opener_ = std::make_unique<LimbOpener>(skinner_.body(), model_->limbs);
}

const SmplPose& GcnPredictor::open(const SmplPose& pose) {
  pose_ = opened(pose);
  return pose_;
}

void GcnPredictor::reset(const SmplPose& pose) { resetOpened(open(pose)); }

void GcnPredictor::resetOpened(const SmplPose& pose) {
  makeBodyFrame(skinner_, pose, frames_[1]);
  frames_[0] = frames_[1];
  r_cur_.setZero();
  r_prev_.setZero();
  for (JointsF& j : past_joints_) j = frames_[1].joints_m;
  steps_ = 0;
  has_state_ = true;
  repeats_ = 0;
}

void GcnPredictor::start(const SmplPose& raw_pose, MatrixX3fR& V_out) {
  const SmplPose& pose = open(raw_pose);
  resetOpened(pose);
  positionsFromResidual(frames_[1], r_cur_, V_out);
  last_projected_ = projection_ ? projection_->project(pose, V_out, thread_choice_.threads()) : 0;
}

void GcnPredictor::refreshShape() {
  skinner_.refreshShape();
  makeShapeParts();
  has_state_ = false;
}

bool GcnPredictor::stillAt(const SmplPose& raw_pose) {
  if (still_after_ < 0) return false;
  const bool same = has_state_ && repeats_ > 0 && raw_pose.pose_rad == last_raw_.pose_rad &&
                    raw_pose.betas == last_raw_.betas && raw_pose.trans_m == last_raw_.trans_m;
  repeats_ = same ? repeats_ + 1 : 1;
  if (!same) last_raw_ = raw_pose;
  // The step after the first whose inputs were all this pose reads what that one read.
  return repeats_ > still_after_;
}

bool GcnPredictor::step(const SmplPose& raw_pose, MatrixX3fR& V_out) {
  if (stillAt(raw_pose)) {
    V_out = last_out_;
    ++reused_;
    return last_ok_;
  }
  const bool ok = compute(raw_pose, V_out);
  if (still_after_ >= 0) {
    last_out_ = V_out;
    last_ok_ = ok;
  }
  return ok;
}

bool GcnPredictor::compute(const SmplPose& raw_pose, MatrixX3fR& V_out) {
  const SmplPose& pose = open(raw_pose);
  if (!has_state_) resetOpened(pose);
  makeBodyFrame(skinner_, pose, frames_[2]);
  const int n = numVertices();
  garmentFeatures(frames_[0], frames_[1], frames_[2], r_cur_, r_prev_, rest_relative_, model_->fps, X_garment_.data(),
                  0, n);
  jointFeatures(frames_[0], frames_[1], frames_[2], model_->fps, X_joint_.data());
  const std::vector<int>& lags = model_->config.history_lags;
  if (!lags.empty()) {
    // The step into frame steps_ + 1 reads frame steps_ + 1 - k; the ring holds the last lags.back() frames, and
    // before the reset every slot is the reset's frame (as training clamps to a sequence's first frame).
    const long size = static_cast<long>(past_joints_.size());
    for (size_t l = 0; l < lags.size(); ++l) {
      history_frames_[l] = &past_joints_[static_cast<size_t>(((steps_ + 1 - lags[l]) % size + size) % size)];
    }
    historyFeatures(frames_[2], history_frames_.data(), static_cast<int>(lags.size()), X_history_.data());
  }
  const auto t0 = std::chrono::steady_clock::now();
  gcnForward(*model_, X_garment_.data(), X_joint_.data(), frames_[2].betas.data(), X_history_.data(), workspace_,
             delta_r_.data(), thread_choice_.threads());
  thread_choice_.record(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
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
  last_projected_ = projection_ ? projection_->project(pose, V_out, thread_choice_.threads()) : 0;
  if (!past_joints_.empty()) {
    ++steps_;
    past_joints_[static_cast<size_t>(steps_ % static_cast<long>(past_joints_.size()))] = frames_[2].joints_m;
  }
  // Shift the window: t+1 becomes t. Swapping keeps every buffer's allocation.
  std::swap(frames_[0], frames_[1]);
  std::swap(frames_[1], frames_[2]);
  return ok;
}

int predictSequence(GcnPredictor& predictor, const std::vector<SmplPose>& poses, std::vector<MatrixX3fR>& out) {
  out.resize(poses.size());
  if (poses.empty()) return 0;
  predictor.start(poses[0], out[0]);
  int rejected = 0;
  for (size_t t = 1; t < poses.size(); ++t) rejected += predictor.step(poses[t], out[t]) ? 0 : 1;
  return rejected;
}

}  // namespace gp
