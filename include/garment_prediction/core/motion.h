#pragma once
// A motion: SMPL poses sampled at a fixed frame rate, and its playback.

#include <string>
#include <vector>

#include "garment_prediction/core/smpl_pose.h"

namespace gp {

struct Motion {
  std::string name;
  double fps = 30.0;               ///< frames per second [Hz]
  std::vector<SmplPose> frames;    ///< frame k is at time k / fps [s]

  double durationS() const { return frames.empty() ? 0.0 : (frames.size() - 1) / fps; }

  /// Pose at time t_s [s]: joint rotations slerped, betas and translation interpolated linearly.
  /// With `loop`, t wraps around the duration; otherwise it is clamped to [0, duration].
  SmplPose sample(double t_s, bool loop) const;
};

/// Interpolates two poses (rotations by quaternion slerp), u in [0, 1].
SmplPose interpolatePoses(const SmplPose& a, const SmplPose& b, double u);

}  // namespace gp
