#pragma once
// A skeleton seen as coordinate frames (tf from a mocap driver or a pose estimator): each joint's pose in the
// skeleton's world frame at one instant, turned into what the Retargeter reads.
//
// The rest pose, against which rotations are measured, is either
// - zero: every joint's rotation relative to its parent at identity, its translation in its parent as seen (the
//   BVH convention; a BVH played on tf gives its own rest skeleton), or
// - first: the first snapshot itself (the subject stands in a known pose, e.g. a T-pose, when the source starts);
//   works whatever orientation each joint's frame has relative to its bone, as pose estimators' frames have.

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "garment_prediction/core/motion/retarget.h"

namespace gp {

enum class RestPoseSource { kZeroRotations, kFirstSnapshot };

/// "zero" | "first"; throws InputError naming the value otherwise.
RestPoseSource parseRestPoseSource(const std::string& text);

class SkeletonFrames {
 public:
  /// `names` and `parents` (-1 for the root, parents first) of the frames. Throws InputError on a bad tree.
  SkeletonFrames(std::vector<std::string> names, std::vector<int> parents, RestPoseSource rest);

  /// The rest skeleton from one snapshot (world_T_frame [frame], skeleton units); remembered for rotations().
  /// Throws InputError if a transform is not finite or not rigid.
  RestSkeleton calibrate(const std::vector<Eigen::Isometry3d>& world_T_frame);
  bool calibrated() const { return calibrated_; }

  /// World rotations relative to the rest pose, per frame (the Retargeter's input); no allocation once `out` has
  /// the size. Requires calibrate().
  void rotations(const std::vector<Eigen::Isometry3d>& world_T_frame, std::vector<Eigen::Quaterniond>& out) const;

  const std::vector<std::string>& names() const { return names_; }
  const std::vector<int>& parents() const { return parents_; }

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  RestPoseSource rest_;
  std::vector<Eigen::Quaterniond> rest_rotation_inverse_;  ///< first: the calibration's world rotations, inverted
  bool calibrated_ = false;
};

}  // namespace gp
