#pragma once
// One SMPL body configuration and its validation.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/body/smpl_joints.h"

namespace gp {

using Betas = Eigen::Matrix<double, kNumBetas, 1>;

/// SMPL parameters of one frame. Everything in SMPL's body frame: y up, x to the body's left, z forward.
struct SmplPose {
  Betas betas = Betas::Zero();                                            ///< shape [unitless]
  Eigen::Matrix<double, kPoseDim, 1> pose_rad = Eigen::Matrix<double, kPoseDim, 1>::Zero();  ///< axis-angle per joint [rad]
  Eigen::Vector3d trans_m = Eigen::Vector3d::Zero();                      ///< root translation [m]

  /// Axis-angle of joint j [rad].
  Eigen::Vector3d jointAxisAngle(int j) const { return pose_rad.segment<3>(3 * j); }
};

/// Sane ranges for an incoming pose; a pose outside them is rejected, not clamped.
struct PoseLimits {
  double max_joint_angle_rad = 6.2832;  ///< |axis-angle| per joint; beyond 2*pi is not a sensible encoding
  double max_abs_beta = 10.0;           ///< |beta_k| [unitless]; SMPL's shape space is about +-3
  double max_abs_trans_m = 1000.0;      ///< |trans| per axis [m]
};

/// Empty if `pose` is finite and within `limits`; otherwise one line naming the first offending field.
std::string checkPose(const SmplPose& pose, const PoseLimits& limits = PoseLimits());

/// Builds a pose from flat arrays (as they arrive from messages or files).
/// Throws InputError naming the array whose size is wrong (betas 10, pose 72, trans 3).
SmplPose makePose(const std::vector<double>& betas, const std::vector<double>& pose_rad,
                  const std::vector<double>& trans_m);

}  // namespace gp
