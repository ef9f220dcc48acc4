#pragma once
// Retargeting a motion-capture skeleton (a BVH clip, or frames read from tf) onto the 24 SMPL joints.
//
// Each SMPL joint is driven by one skeleton joint, shares one along a chain, or is left out (joint_map.h). The
// skeleton's axes come from its rest pose (up = the map's up_axis, y for BVH; left = from the right to the left
// hip), giving a rotation C into SMPL's frame. The rest pose need not be a T-pose (CMU's has the legs splayed 20
// degrees): each driven SMPL joint j gets a rest alignment A_j, the smallest rotation taking its SMPL T-pose bone
// onto the skeleton's rest bone (where the SMPL bone's end is left out: onto the bone to the skeleton joint's only
// child, e.g. a BVH end site, if it has exactly one), times the map's rest correction. Then
//   R_world_smpl(j, t) = C * G(src(j), t) * C^T * A_j,
// with G the skeleton joint's world rotation relative to its rest and src(j) the skeleton joint right above the
// joint that drives j's bone end (map(j) itself unless the skeleton has extra joints between), so every SMPL bone
// points where the skeleton's bone points at every frame, the skeleton's rest pose maps onto its own shape, and
// SMPL's zero pose stays the T-pose. The bone end of j is its SMPL bone child, or, through left-out joints, the
// next driven joint along the bone chain. Joints below the top of a shared chain get R_base * (R_base^T R_top)^(k/n),
// left-out joints their parent's rotation. Local SMPL rotations follow through the SMPL tree. The root translation
// is scaled from skeleton units to metres (leg length ratio unless given) and kept in the skeleton's placement, so
// a BVH's floor (y = 0) stays the world floor y = 0.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/motion/bvh_clip.h"
#include "garment_prediction/core/motion/joint_map.h"
#include "garment_prediction/core/motion/motion.h"

namespace gp {

/// A skeleton in its rest pose, in its own world axes and length unit.
struct RestSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;                     ///< -1 for the root; parents precede children
  std::vector<Eigen::Vector3d> positions;       ///< rest joint positions [skeleton units]
};

/// The rest skeleton of a BVH clip: its offsets with every rotation at identity.
RestSkeleton bvhRestSkeleton(const BvhClip& clip);

/// Per-clip retargeting quality, over all frames and the bones both skeletons have.
struct RetargetReport {
  double scale_m_per_unit = 0.0;
  double max_rest_alignment_deg = 0.0;   ///< largest A_j: how far the rest pose is from a T-pose
  double mean_bone_direction_error_deg = 0.0;
  double max_bone_direction_error_deg = 0.0;
  double mean_joint_position_error_m = 0.0;  ///< driven joints, after scaling; includes bone length mismatch
  double max_joint_position_error_m = 0.0;
  std::vector<std::pair<int, int>> bones;    ///< SMPL (joint, bone end) pairs compared: driven, distinct joints
  std::vector<int> left_out;                 ///< SMPL joints filled in from their parent
  std::vector<int> shared;                   ///< SMPL joints below the top of a shared chain (rotation split)
  int dropped_start_frames = 0;          ///< leading frames openMotion dropped (dropDiscontinuousStart)
  double start_jump_rad_s = 0.0;         ///< the joint speed from the clip's first frame to its second
};

/// Retargets poses of one skeleton; built once (the alignments), then applied per frame without allocation.
class Retargeter {
 public:
  /// Throws InputError if a mapped joint is not in the skeleton, a shared or driven bone end is not below the
  /// joint it ends, or the scale cannot be found (the legs' mapped joints all at one place).
  Retargeter(const RestSkeleton& rest, const JointMap& map, const SmplBody& body);

  /// Skeleton joints whose rotations retarget() reads (others may hold anything), and the root joint.
  const std::vector<int>& requiredJoints() const { return required_; }
  int rootJoint() const { return driver_[0]; }
  /// The skeleton joint that drives SMPL joint j (-1 if left out).
  int driver(int j) const { return driver_[j]; }

  /// `world_rotations` [skeleton joint]: rotation relative to the rest pose, in the skeleton's world axes;
  /// `root_position` of the root joint [skeleton units]. The pose carries the body's betas.
  void retarget(const std::vector<Eigen::Quaterniond>& world_rotations, const Eigen::Vector3d& root_position,
                SmplPose& pose) const;

  /// A skeleton direction or position in SMPL's frame and metres.
  Eigen::Vector3d toSmplDirection(const Eigen::Vector3d& d) const { return C_ * d; }
  Eigen::Vector3d toSmplPosition_m(const Eigen::Vector3d& p) const { return scale_ * (C_ * p); }

  /// Fills the static part of a report (scale, alignment, bones, left-out and shared joints).
  void describe(RetargetReport& report) const;

 private:
  enum class Kind { kDriven, kShared, kLeftOut };
  const SmplBody& body_;
  Eigen::Matrix3d C_;  ///< SMPL <- skeleton
  double scale_ = 0.0;
  std::array<int, kNumJoints> driver_{}, src_{}, bone_end_{};
  std::array<Kind, kNumJoints> kind_{};
  std::array<int, kNumJoints> chain_base_{}, chain_top_{};  ///< for kShared
  std::array<double, kNumJoints> chain_fraction_{};        ///< k / n for kShared
  std::array<Eigen::Matrix3d, kNumJoints> A_;
  double max_align_rad_ = 0.0;
  std::vector<int> required_;
};

/// Retargets every frame of a clip. Throws InputError as Retargeter does.
Motion retargetBvh(const BvhClip& clip, const JointMap& map, const SmplBody& body, RetargetReport* report = nullptr);

}  // namespace gp
