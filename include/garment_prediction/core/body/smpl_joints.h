#pragma once
// The SMPL skeleton: 24 joints, their order and kinematic tree (Loper et al., "SMPL", 2015).

#include <array>
#include <string>

namespace gp {

constexpr int kNumJoints = 24;
constexpr int kNumBetas = 10;
constexpr int kPoseDim = 3 * kNumJoints;              ///< axis-angle per joint
constexpr int kPoseFeatureDim = 9 * (kNumJoints - 1);  ///< SMPL pose-blend-shape input (207)

/// Parent of each joint in SMPL order; -1 for the root (pelvis).
constexpr std::array<int, kNumJoints> kSmplParents = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8,
                                                       9,  9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};

/// The child that gives each joint's bone its direction (spine3 -> neck, not the collars); -1 for leaves and for
/// the pelvis, whose three children leave no single bone.
constexpr std::array<int, kNumJoints> kSmplBoneChild = {-1, 4,  5,  6,  7,  8,  9,  10, 11, 12, -1, -1,
                                                         15, 16, 17, -1, 18, 19, 20, 21, 22, 23, -1, -1};

/// SMPL joint names in SMPL order ("pelvis", "left_hip", ..., "right_hand").
const std::array<std::string, kNumJoints>& smplJointNames();

/// Index of a SMPL joint by name, or -1 if there is none.
int smplJointIndex(const std::string& name);

}  // namespace gp
