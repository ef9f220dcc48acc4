#pragma once
// The check every incoming pose passes before it drives anything: finite and in range (checkPose), for the
// expected body, and not older than the last accepted one.

#include <string>

#include "garment_prediction/core/body/smpl_pose.h"

namespace gp {

struct PoseGateConfig {
  PoseLimits limits;
  std::string body_id;  ///< accept only this body_id; empty = any
  /// A pose older than the last accepted one is rejected; this many in a row (a rosbag loop, a restarted source)
  /// start a new stream: the last of them is accepted and restarted() says so. >= 1.
  int restart_after_backward = 3;
};

class PoseGate {
 public:
  explicit PoseGate(PoseGateConfig config = PoseGateConfig()) : config_(std::move(config)) {}

  /// Empty if the pose is accepted (and `stamp_s` becomes the last accepted stamp [s]); otherwise one line
  /// naming what was wrong, and nothing changes.
  std::string admit(const SmplPose& pose, const std::string& body_id, double stamp_s);

  /// Whether the last accepted pose started a new stream (see restart_after_backward).
  bool restarted() const { return restarted_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }
  const std::string& lastRejection() const { return last_rejection_; }

 private:
  PoseGateConfig config_;
  bool have_stamp_ = false;
  bool restarted_ = false;
  int backward_in_a_row_ = 0;
  double last_stamp_s_ = 0.0;
  long accepted_ = 0, rejected_ = 0;
  std::string last_rejection_;
};

}  // namespace gp
