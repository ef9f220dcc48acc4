#pragma once
// Retargeting a BVH clip onto the 24 SMPL joints.
//
// Each SMPL joint is mapped to one BVH joint (YAML map). The BVH's axes are detected from its rest skeleton
// (up = the file's y, left = from the right to the left hip), giving a rotation C into SMPL's frame. The BVH's
// rest pose need not be a T-pose (CMU's has the legs splayed 20 degrees): each SMPL joint with a mapped child
// gets a rest alignment A_j, the smallest rotation taking its SMPL T-pose bone onto the BVH's rest bone. Then
//   R_world_smpl(j, t) = C * R_world_bvh(src(j), t) * C^T * A_j,
// with src(j) the BVH joint right above map(child(j)) (map(j) itself unless the BVH has extra joints between),
// so every SMPL bone points where the BVH bone points at every frame, the BVH's rest pose maps onto its own
// shape, and SMPL's zero pose stays the T-pose. Local SMPL rotations follow from the world ones through the
// SMPL tree. The root translation is scaled from BVH units to metres (leg length ratio unless given) and
// kept in the BVH's placement, so its floor (y = 0) stays the world floor y = 0.

#include <array>
#include <string>

#include "garment_prediction/core/motion/bvh_clip.h"
#include "garment_prediction/core/motion/motion.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp {

/// SMPL joint -> BVH joint name; read from YAML:
///   scale_m_per_unit: auto | <number>   # BVH units -> metres
///   joints: { pelvis: Hips, left_hip: LeftUpLeg, ... }   # all 24 SMPL joints
struct JointMap {
  std::array<std::string, kNumJoints> bvh_joint;
  double scale_m_per_unit = 0.0;  ///< 0 = automatic (leg length ratio)
};

/// Throws FileError naming the file and the missing or unknown joint.
JointMap loadJointMap(const std::string& path);

/// Per-clip retargeting quality, over all frames and all mapped bones.
struct RetargetReport {
  double scale_m_per_unit = 0.0;
  double max_rest_alignment_deg = 0.0;   ///< largest A_j: how far the BVH rest pose is from a T-pose
  double mean_bone_direction_error_deg = 0.0;
  double max_bone_direction_error_deg = 0.0;
  double mean_joint_position_error_m = 0.0;  ///< after scaling, root-aligned; includes bone length mismatch
  double max_joint_position_error_m = 0.0;
  int dropped_start_frames = 0;          ///< leading frames openMotion dropped (dropDiscontinuousStart)
  double start_jump_rad_s = 0.0;         ///< the joint speed from the clip's first frame to its second
};

/// Retargets every frame. `body` supplies SMPL's rest joints (its bone directions define the T-pose);
/// the poses carry the body's betas. Throws InputError if a mapped joint is missing in the clip.
Motion retargetBvh(const BvhClip& clip, const JointMap& map, const SmplBody& body, RetargetReport* report = nullptr);

}  // namespace gp
