#pragma once
// Which joint of a motion-capture skeleton (a BVH file's, or frames on tf) drives each SMPL joint.
//
// YAML:
//   scale_m_per_unit: auto | <number>   # skeleton length unit -> metres; auto = the body's leg length ratio
//   up_axis: y                          # the skeleton's up axis in its world frame: x | y | z | -x | -y | -z
//   joints:                             # SMPL joint -> skeleton joint
//     pelvis: Hips
//     spine2: Chest
//     spine3: Chest                     # shared: the chest's rotation is split over spine2 and spine3
//     left_foot: ~                      # left out: follows its parent (every SMPL joint must be named)
//   rest_correction_deg:                # optional, per SMPL joint: axis-angle [deg] in SMPL's T-pose axes
//     left_wrist: [0, 0, -10]
//
// Rules (retarget.h applies them):
// - pelvis, left_hip and right_hip must be mapped: they give the skeleton's left-right axis and its root.
// - A left-out joint keeps its T-pose rotation relative to its parent (identity local rotation); the bone of its
//   parent then runs through it to the next mapped joint along SMPL's bone chain.
// - SMPL joints sharing a skeleton joint must form a chain along SMPL's bone chain (spine1 -> spine2 -> spine3,
//   collar -> shoulder, hip -> knee); the top joint of the chain takes the skeleton joint's rotation and the
//   rotation from the chain's parent to it is split equally over the chain.
// - A rest correction R_c says how the skeleton's rest pose differs from SMPL's T-pose at that joint beyond what
//   its bone directions show (a twist about the bone, or the orientation of a joint whose child is left out):
//   at the skeleton's rest pose the SMPL joint's world rotation is A_j * R_c (A_j the bone alignment).

#include <array>
#include <string>

#include <Eigen/Core>

#include "garment_prediction/core/body/smpl_joints.h"

namespace gp {

struct JointMap {
  std::array<std::string, kNumJoints> skeleton_joint;    ///< empty = left out
  std::array<Eigen::Vector3d, kNumJoints> rest_correction_rad;  ///< axis-angle, SMPL T-pose axes (zero = none)
  double scale_m_per_unit = 0.0;                         ///< 0 = automatic (leg length ratio)
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();         ///< the skeleton world's up axis (unit)

  JointMap() { rest_correction_rad.fill(Eigen::Vector3d::Zero()); }
  bool mapped(int j) const { return !skeleton_joint[j].empty(); }
};

/// Reads and checks a map: unknown SMPL names, an unmapped pelvis or hip, a bad axis, scale or correction, and
/// shared joints that are not a chain are FileErrors naming the file and the joint.
JointMap loadJointMap(const std::string& path);

/// The same checks on a map built in code; throws InputError.
void validateJointMap(const JointMap& map);

/// "x" | "y" | "z" with an optional "-": the unit axis; throws InputError otherwise.
Eigen::Vector3d parseAxis(const std::string& text);

}  // namespace gp
