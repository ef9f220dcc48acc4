#pragma once
// A BVH motion-capture clip (imported with assimp) and its forward kinematics.

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace gp {

/// Skeleton and per-frame joint rotations of a BVH file, in the file's own units and axes.
/// End sites are joints too (named "EndSite_<parent>", identity rotation) so leaf bones have a direction.
/// The format's variants: a root with or without position channels (without: it stays at its offset), position
/// channels on other joints (their translation from the parent each frame, in place of the offset), the channels
/// of a joint in any order, 3 or 6 of them, one frame or many.
struct BvhClip {
  std::vector<std::string> names;
  std::vector<int> parents;                        ///< -1 for the root; parents precede children
  std::vector<Eigen::Vector3d> offsets;            ///< rest offset from the parent [file units]
  double fps = 0.0;                                ///< [Hz], from the file's Frame Time
  std::vector<std::vector<Eigen::Quaterniond>> local_rotations;  ///< [frame][joint]
  std::vector<Eigen::Vector3d> root_positions;     ///< [frame] root translation [file units]
  /// Per joint, whether the file gives it position channels (the root's are root_positions).
  std::vector<bool> translated;
  /// [frame][joint]: a translated non-root joint's translation from its parent [file units]; empty if none is.
  std::vector<std::vector<Eigen::Vector3d>> local_translations;

  int numFrames() const { return static_cast<int>(root_positions.size()); }
  int numJoints() const { return static_cast<int>(names.size()); }
  /// Index of a joint by name, -1 if absent.
  int jointIndex(const std::string& name) const;
};

/// Reads a BVH file with assimp. Throws FileError naming the file and what assimp or the check found wrong
/// (no hierarchy, no motion, frame count mismatch, non-finite values), and for a non-root joint with position
/// channels but no rotation channels, whose positions assimp's reader drops.
BvhClip loadBvh(const std::string& path);

/// Forward kinematics of one frame: global joint positions [file units] and, optionally, global rotations.
/// frame = -1 gives the rest pose (all rotations identity, root at the origin).
std::vector<Eigen::Vector3d> bvhForwardKinematics(const BvhClip& clip, int frame,
                                                  std::vector<Eigen::Quaterniond>* global_rotations = nullptr);

}  // namespace gp
