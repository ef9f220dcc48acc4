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

  /// Pose at time t_s [s] playing forward, then backward, and so on: continuous at the turns, unlike looping
  /// (what a simulation driven past the motion's end needs).
  SmplPose samplePingPong(double t_s) const;
};

/// Largest joint rotation between consecutive frames divided by the frame time [rad/s], over all joints.
double jointSpeedRadS(const Motion& motion, size_t frame);

/// Drops leading frames that jump to the next one faster than `max_joint_speed_rad_s` (motion-capture files
/// often begin with a calibration T-pose frame, e.g. the CMU files). Returns how many frames were dropped.
int dropDiscontinuousStart(Motion& motion, double max_joint_speed_rad_s = 30.0);

/// Interpolates two poses (rotations by quaternion slerp), u in [0, 1].
SmplPose interpolatePoses(const SmplPose& a, const SmplPose& b, double u);

}  // namespace gp
