#pragma once
// What cloth collides with: planes, spheres, and the mannequin's analytic body (its round cones moving with
// the skeleton). Each returns the signed distance [m] of a point (negative inside), the outward normal, and how
// far the surface point moved over the last substep (for friction).

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "garment_prediction/core/body_primitive.h"
#include "garment_prediction/core/smpl_joints.h"

namespace gp {

struct PlaneCollider {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  ///< unit, pointing to the free side
  double offset_m = 0.0;                              ///< plane: normal . x = offset
};

struct SphereCollider {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();  ///< current velocity (moving balls)
  double radius_m = 0.1;
};

/// The mannequin as a collider: primitives rigidly attached to joints, posed by joint transforms.
/// Distance is the smooth union (same blend as the mesh) over each point's candidate primitives.
class BodyCollider {
 public:
  /// `primitives` already shaped (shapedPrimitives); blend_m as used to mesh the body.
  BodyCollider(std::vector<BodyPrimitive> primitives, double blend_m);

  /// Sets the body's joint frames (world_T_joint * translate(-J_rest), i.e. the skinning transforms) for the
  /// current substep; the previous ones are kept for surface velocity.
  void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning);

  /// Chooses for each point the primitives within `radius_m` of it (at most 4); call once per frame.
  void selectCandidates(const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& X, double radius_m);

  /// Signed distance of point X_i (i indexes the candidate lists), outward normal, surface displacement since the
  /// previous setPose. Returns false if the point has no candidate (far from the body).
  bool query(int i, const Eigen::Vector3d& x, double& distance, Eigen::Vector3d& normal,
             Eigen::Vector3d& surface_motion) const;

  size_t numPrimitives() const { return primitives_.size(); }

 private:
  std::vector<BodyPrimitive> primitives_;
  double blend_m_;
  std::array<Eigen::Isometry3d, kNumJoints> pose_, prev_pose_, pose_inv_;
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> candidates_;  ///< -1 = none
};

}  // namespace gp
