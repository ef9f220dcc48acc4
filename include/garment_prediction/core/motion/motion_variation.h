#pragma once
// Variations of a motion that a dataset plans beside it: the motion mirrored left for right, and played faster or
// slower.

#include "garment_prediction/core/motion/motion.h"

namespace gp {

/// The index of each SMPL joint's mirror twin (left_hip <-> right_hip, ...; the spine, neck, head and pelvis are
/// their own), from the joints' names.
const std::array<int, kNumJoints>& smplMirrorJoints();

/// The pose mirrored through the body's sagittal plane (x -> -x in SMPL's frame): each joint takes its twin's
/// rotation reflected (axis-angle (x, y, z) -> (x, -y, -z)) and the root's translation its x negated; betas are
/// kept. On a left-right symmetric body it poses the mirror image; mirroring twice gives the pose back.
SmplPose mirroredPose(const SmplPose& pose);

/// Every frame mirrored (mirroredPose); the name gains "|mirrored".
Motion mirrored(const Motion& motion);

/// The motion played `speed` times as fast, resampled at its own frame rate (Motion::sample: slerped rotations):
/// frame k of the result is the source at k * speed / fps. Speed 1 returns the motion as it is. Throws InputError
/// for a speed that is not finite or outside [kMinMotionSpeed, kMaxMotionSpeed].
inline constexpr double kMinMotionSpeed = 0.25;
inline constexpr double kMaxMotionSpeed = 4.0;
Motion retimed(const Motion& motion, double speed);

}  // namespace gp
