#include "garment_prediction/core/runtime/garment_stream.h"

#include <cmath>

#include "garment_prediction/core/util/error.h"

namespace gp {

void validateGarmentStreamConfig(const GarmentStreamConfig& c) {
  if (c.threads < 1) throw InputError("garment stream: threads must be at least 1");
  if (!(c.max_gap_s > 0)) throw InputError("garment stream: max_gap_s must be positive");
  if (!(c.max_root_jump_m > 0)) throw InputError("garment stream: max_root_jump_m must be positive");
  if (!(c.betas_tolerance >= 0)) throw InputError("garment stream: betas_tolerance must be non-negative");
  if (!std::isfinite(c.body_clearance_m)) throw InputError("garment stream: body_clearance_m must be finite");
  if (c.gate.restart_after_backward < 1) throw InputError("garment stream: restart_after_backward must be at least 1");
}

GarmentStream::GarmentStream(std::shared_ptr<const BodyModel> body, const TriangleMesh& garment,
                             std::shared_ptr<const GcnModel> model, const GarmentStreamConfig& config,
                             const std::string& garment_name, const std::string& model_name)
    : config_(config), gate_(config.gate) {
  validateGarmentStreamConfig(config_);
  body_ = std::make_unique<SmplBody>(std::move(body));
  if (model) {
    checkModelFitsGarment(*model, garment, model_name, garment_name);
    GcnPredictorConfig pc;
    pc.threads = config_.threads;
    pc.body_clearance_m = config_.body_clearance_m;
    pc.reuse_still = config_.reuse_still;
    predictor_ = std::make_unique<GcnPredictor>(std::move(model), *body_, pc);
  } else {
    skinner_ = std::make_unique<GarmentSkinner>(*body_, garment);
  }
  pose_.betas = body_->betas();
}

std::string GarmentStream::admit(const SmplPose& pose, const std::string& body_id, double stamp_s) {
  std::string why = gate_.admit(pose, body_id, stamp_s);
  if (!why.empty()) return why;
  // A new stream (stamps gone back, another body) takes its first pose's betas as they are, as a fresh stream does.
  if (gate_.restarted() || body_id != body_id_) shaped_ = false;
  pose_ = pose;
  body_pose_ready_ = false;
  body_id_ = body_id;
  stamp_s_ = stamp_s;
  return why;
}

void GarmentStream::updateShape() {
  // The first pose gives the body its shape as it is (as gp eval takes a sequence's betas); after it, within the
  // tolerance the body keeps its shape: the pose is used with the body's betas.
  const double change = (pose_.betas - body_->betas()).cwiseAbs().maxCoeff();
  if (shaped_ ? change > config_.betas_tolerance : change > 0) {
    body_->setShape(pose_.betas);
    if (skinner_) skinner_->refreshShape();
    if (predictor_) predictor_->refreshShape();  // re-anchors on the new body (and its opener); a restart follows
    reshaped_ = true;
    ++reshapes_;
  }
  shaped_ = true;
  pose_.betas = body_->betas();
}

void GarmentStream::predict(MatrixX3fR& V_out) {
  updateShape();
  const Skeleton skeleton = body_->skeleton(pose_);
  if (skinner_) {
    skinner_->skin(pose_, skeleton, V_out);
    return;
  }
  const char* restart = nullptr;
  double amount = 0.0;
  if (!have_last_) {
    restart = "first pose";
  } else if (gate_.restarted()) {
    restart = "stamps went back (a new stream)";
  } else if (reshaped_) {
    restart = "body shape changed";
  } else if (stamp_s_ - last_stamp_s_ > config_.max_gap_s) {
    restart = "gap [s]";
    amount = stamp_s_ - last_stamp_s_;
  } else if (body_id_ != last_body_id_) {
    restart = "body_id changed";
  } else if ((pose_.trans_m - last_trans_m_).norm() > config_.max_root_jump_m) {
    restart = "root jumped [m]";
    amount = (pose_.trans_m - last_trans_m_).norm();
  }
  if (restart) {
    if (have_last_) {
      ++restarts_;
      last_restart_ = amount > 0 ? std::string(restart) + " " + std::to_string(amount) : restart;
    }
    predictor_->start(pose_, V_out);  // predictSequence's start: what gp eval scores
  } else if (!predictor_->step(pose_, V_out)) {
    ++fallbacks_;
  }
  body_pose_ = predictor_->lastPose();
  body_pose_ready_ = true;
  reshaped_ = false;
  have_last_ = true;
  last_stamp_s_ = stamp_s_;
  last_body_id_ = body_id_;
  last_trans_m_ = pose_.trans_m;
}

void GarmentStream::bodyVertices(MatrixX3dR& V_out) {
  updateShape();
  if (!body_pose_ready_) {
    body_pose_ = predictor_ ? predictor_->opened(pose_) : pose_;
    body_pose_ready_ = true;
  }
  body_->posedVertices(body_pose_, body_->skeleton(body_pose_), V_out);
}

}  // namespace gp
