#pragma once
// The mannequin as a collider: its round cones rigidly attached to joints. The distance is the smooth union
// (the blend used to mesh the body) over each point's candidate primitives: the kMaxCandidates nearest within the
// radius, at the start of the frame or at its end (so a part that closes in during the frame is one).
//
// Pinches: where two body parts face each other closer than the pinch gap (an arm against the torso, a closed
// elbow) there is no room for cloth outside both, and pushing it out of one pushes it into the other. A point
// inside one primitive and within the gap of another whose surface faces it (normals more than 120 degrees
// apart), where the two parts are apart in the rest pose (so the body's own blends, torso into hips, are not
// pinches), is reported as pinched (BodyContact::pinched) with the mid-surface between them, where d_1 = d_2.

#include <vector>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/physics/colliders.h"

namespace gp {

class PrimitiveBodyCollider : public BodyCollider {
 public:
  /// The mannequin's torso alone is 9 stacked cones: 4 left 44 of the 10k shirt's vertices without a part 2 cm
  /// from them.
  static constexpr int kMaxCandidates = 8;

  /// `primitives` already shaped (shapedPrimitives), in the rest pose; blend_m as used to mesh the body;
  /// pinch_gap_m: body parts closer than this hold cloth between them (two cloth layers and their margin).
  PrimitiveBodyCollider(std::vector<BodyPrimitive> primitives, double blend_m, double pinch_gap_m = 0.02);

  void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) override;
  void selectCandidates(const MatrixX3dR& X, double radius_m, int threads = 1,
                        const std::array<Eigen::Isometry3d, kNumJoints>* until = nullptr) override;
  bool query(int i, const Eigen::Vector3d& x, BodyContact& contact) const override;

  size_t numPrimitives() const { return primitives_.size(); }

 private:
  bool apartAtRest(int a, int b, const Eigen::Vector3d& x) const;

  std::vector<BodyPrimitive> primitives_;
  std::vector<BodyPrimitive> posed_;  ///< primitives_ moved to the current pose
  double blend_m_, pinch_gap_m_;
  std::array<Eigen::Isometry3d, kNumJoints> pose_, prev_pose_, pose_inv_;
  std::vector<BodyPrimitive> until_;  ///< primitives_ at the `until` pose of the last selectCandidates
  Eigen::Matrix<int, Eigen::Dynamic, kMaxCandidates, Eigen::RowMajor> candidates_;  ///< nearest first, -1 = none
};

}  // namespace gp
