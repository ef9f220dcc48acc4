#pragma once
// The mannequin as a collider: its round cones rigidly attached to joints. The distance is the smooth union
// (the blend used to mesh the body) over each point's candidate primitives: the kMaxCandidates nearest within the
// radius, at the start of the frame or at its end (so a part that closes in during the frame is one). Only parts
// that meet at rest are blended: an arm lowered onto the torso stays two surfaces (their union webbed the gap up to
// blend / 4 deep, which the body's mesh, made at rest, does not have), and the distance is the nearer one's.
//
// Pinches: where two body parts face each other closer than the pinch gap (an arm against the torso, a closed
// elbow) there is no room for cloth outside both, and pushing it out of one pushes it into the other. A point
// inside one primitive and within the gap of another whose surface faces it (normals more than 120 degrees
// apart), where the two parts are apart in the rest pose (so the body's own blends, torso into hips, are not
// pinches), is reported as pinched (BodyContact::pinched) with the mid-surface between them, where d_1 = d_2.

#include <cstdint>
#include <vector>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/physics/colliders.h"

namespace gp {

class PrimitiveBodyCollider : public BodyCollider {
 public:
  /// The mannequin's torso alone is 9 stacked cones: 4 left 44 of the 10k shirt's vertices without a part 2 cm
  /// from them.
  static constexpr int kMaxCandidates = 8;
  static_assert(kMaxCandidates * kMaxCandidates <= 64, "apart_ holds a pair per bit");

  /// `primitives` already shaped (shapedPrimitives), in the rest pose; blend_m as used to mesh the body;
  /// pinch_gap_m: body parts closer than this hold cloth between them (two cloth layers and their margin).
  PrimitiveBodyCollider(std::vector<BodyPrimitive> primitives, double blend_m, double pinch_gap_m = 0.02);

  void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) override;
  void selectCandidates(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, int threads = 1,
                        const std::array<Eigen::Isometry3d, kNumJoints>* until = nullptr) override;
  /// The bound: the smooth union of all of a point's candidates, nearest first, which is below the union of any
  /// group of them (the smooth minimum is monotone in each argument and below both).
  void selectNear(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, double within_m, std::vector<char>& near,
                  int threads = 1) override;
  bool query(int i, const Eigen::Vector3d& x, BodyContact& contact) const override;
  /// The smooth union of the candidates that are not apart at rest from the nearest one, then that of the others.
  int queryParts(int i, const Eigen::Vector3d& x, std::array<BodyContact, kMaxParts>& parts) const override;

  size_t numPrimitives() const { return primitives_.size(); }

 private:
  /// selectCandidates for point i at x; with within_m finite, its candidates are dropped (returns false) when the
  /// smooth union of their distances is at least within_m.
  bool selectPoint(int i, const Eigen::Vector3d& x, double radius_m, bool until, double within_m);
  /// The point carried back to the rest pose by either part's joint (x_a by a's, x_b by b's) is clear of the other
  /// part.
  bool apartAtRest(int a, int b, const Eigen::Vector3d& x_a, const Eigen::Vector3d& x_b) const;
  /// Point i's candidates a and b (slots) apart at rest, as of the last selectCandidates.
  bool apart(int i, int a, int b) const { return (apart_[i] >> (a * kMaxCandidates + b)) & 1; }
  /// Distances and gradients of point i's candidates at x; returns their count.
  int candidateDistances(int i, const Eigen::Vector3d& x, std::array<double, kMaxCandidates>& dist,
                         std::array<Eigen::Vector3d, kMaxCandidates>& grad) const;
  /// queryParts from the candidates' distances.
  int partsOf(int i, const Eigen::Vector3d& x, const std::array<double, kMaxCandidates>& dist,
              const std::array<Eigen::Vector3d, kMaxCandidates>& grad, int count,
              std::array<BodyContact, kMaxParts>& parts) const;
  /// The smooth union of the candidates c of point i with group[c] == which, as a contact at x.
  void smoothUnion(int i, const Eigen::Vector3d& x, const std::array<double, kMaxCandidates>& dist,
                   const std::array<Eigen::Vector3d, kMaxCandidates>& grad, const std::array<char, kMaxCandidates>& group,
                   char which, int count, BodyContact& contact) const;
  /// How far the surface of point i's candidate c moved under x since the previous pose.
  Eigen::Vector3d surfaceMotion(int i, int c, const Eigen::Vector3d& x) const;

  std::vector<BodyPrimitive> primitives_;
  std::vector<BodyPrimitive> posed_;  ///< primitives_ moved to the current pose
  double blend_m_, pinch_gap_m_;
  std::array<Eigen::Isometry3d, kNumJoints> pose_, prev_pose_, pose_inv_;
  std::vector<BodyPrimitive> until_;  ///< primitives_ at the `until` pose of the last selectCandidates
  std::array<Eigen::Isometry3d, kNumJoints> until_inv_;  ///< that pose's inverse
  Eigen::Matrix<int, Eigen::Dynamic, kMaxCandidates, Eigen::RowMajor> candidates_;  ///< nearest first, -1 = none
  int selected_ = 0;  ///< points of the last selectCandidates (candidates_ keeps the rows of the most ever)
  std::vector<uint64_t> apart_;  ///< per point: bit a * kMaxCandidates + b set if its candidates a, b are apart at rest
  std::vector<Eigen::Vector4d> bounds_, until_bounds_;  ///< each cone's bounding sphere (centre, radius): posed_, until_
};

}  // namespace gp
