#pragma once
// A motion: SMPL poses sampled at a fixed frame rate, and its playback.

#include <string>
#include <vector>

#include "garment_prediction/core/body/smpl_pose.h"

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

/// Drops leading frames that jump into the motion (motion-capture files often begin with a calibration T-pose
/// frame, e.g. the CMU files). Frame f (among the first kJumpWindow) jumps when its speed to the next frame exceeds
/// both `min_jump_rad_s` and kJumpRatio times the fastest of the kJumpWindow frames after it; the motion then
/// starts after the last such frame. A clip that starts mid-stride (CMU toes reach ~50 rad/s at foot strikes)
/// keeps its frames. Returns how many were dropped; at least two frames remain.
inline constexpr double kJumpRatio = 4.0;
inline constexpr int kJumpWindow = 10;
int dropDiscontinuousStart(Motion& motion, double min_jump_rad_s = 30.0);

/// Interpolates two poses (rotations by quaternion slerp), u in [0, 1].
SmplPose interpolatePoses(const SmplPose& a, const SmplPose& b, double u);

}  // namespace gp
