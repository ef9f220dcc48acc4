#pragma once
// A BVH motion-capture clip (imported with assimp) and its forward kinematics.

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace gp {

/// Skeleton and per-frame joint rotations of a BVH file, in the file's own units and axes.
/// End sites are joints too (named "EndSite_<parent>", identity rotation) so leaf bones have a direction.
struct BvhClip {
  std::vector<std::string> names;
  std::vector<int> parents;                        ///< -1 for the root; parents precede children
  std::vector<Eigen::Vector3d> offsets;            ///< rest offset from the parent [file units]
  double fps = 0.0;                                ///< [Hz], from the file's Frame Time
  std::vector<std::vector<Eigen::Quaterniond>> local_rotations;  ///< [frame][joint]
  std::vector<Eigen::Vector3d> root_positions;     ///< [frame] root translation [file units]

  int numFrames() const { return static_cast<int>(root_positions.size()); }
  int numJoints() const { return static_cast<int>(names.size()); }
  /// Index of a joint by name, -1 if absent.
  int jointIndex(const std::string& name) const;
};

/// Reads a BVH file with assimp. Throws FileError naming the file and what assimp or the check found wrong
/// (no hierarchy, no motion, frame count mismatch, non-finite values).
BvhClip loadBvh(const std::string& path);

/// Forward kinematics of one frame: global joint positions [file units] and, optionally, global rotations.
/// frame = -1 gives the rest pose (all rotations identity, root at the origin).
std::vector<Eigen::Vector3d> bvhForwardKinematics(const BvhClip& clip, int frame,
                                                  std::vector<Eigen::Quaterniond>* global_rotations = nullptr);

}  // namespace gp
