#include "garment_prediction/core/body/pose_gate.h"

#include <cmath>

namespace gp {

std::string PoseGate::admit(const SmplPose& pose, const std::string& body_id, double stamp_s) {
  std::string why;
  const bool backward = have_stamp_ && std::isfinite(stamp_s) && stamp_s < last_stamp_s_;
  const bool restart = backward && backward_in_a_row_ + 1 >= config_.restart_after_backward;
  if (!config_.body_id.empty() && body_id != config_.body_id) {
    why = "body_id '" + body_id + "' is not '" + config_.body_id + "'";
  } else if (!std::isfinite(stamp_s)) {
    why = "stamp is not finite";
  } else if (have_stamp_ && stamp_s < last_stamp_s_ && !restart) {
    why = "stamp " + std::to_string(stamp_s) + " s is before the previous " + std::to_string(last_stamp_s_) + " s";
  } else {
    why = checkPose(pose, config_.limits);
  }
  if (!why.empty()) {
    if (backward && checkPose(pose, config_.limits).empty()) ++backward_in_a_row_;
    ++rejected_;
    last_rejection_ = why;
    return why;
  }
  have_stamp_ = true;
  restarted_ = restart;
  backward_in_a_row_ = 0;
  last_stamp_s_ = stamp_s;
  ++accepted_;
  return why;
}

}  // namespace gp
