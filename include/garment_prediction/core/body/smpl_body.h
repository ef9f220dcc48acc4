#pragma once
// The SMPL forward pass (Loper et al. 2015): shape blend shapes, joint regression, pose blend shapes and
// linear blend skinning, split where results can be cached: shape once per body, skeleton once per frame.

#include <array>
#include <memory>

#include <Eigen/Geometry>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/body/smpl_pose.h"
#include "garment_prediction/core/body/sparse_weights.h"

namespace gp {

using Joints = Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>;  ///< 24 x 3 [m]

/// A posed skeleton, SMPL frame, root translation included.
struct Skeleton {
  std::array<Eigen::Isometry3d, kNumJoints> world_T_joint;  ///< joint frames (rest-aligned axes) in the world
  std::array<Eigen::Isometry3d, kNumJoints> skinning;       ///< world_T_joint * translate(-J_rest): maps rest to posed
  Eigen::Vector3d jointPosition(int j) const { return world_T_joint[j].translation(); }
};

/// Skeleton for `pose` given rest joint positions J (24 x 3) and the kinematic tree.
Skeleton poseSkeleton(const Joints& J_rest, const std::array<int, kNumJoints>& parents, const SmplPose& pose);

/// SMPL's pose feature: (R_j - I) flattened row-major for joints 1..23 (207 values).
Eigen::Matrix<double, kPoseFeatureDim, 1> poseFeature(const SmplPose& pose);

/// A body model with its shape applied. Copy is deleted: it holds per-body caches.
class SmplBody {
 public:
  explicit SmplBody(std::shared_ptr<const BodyModel> model);
  SmplBody(const SmplBody&) = delete;
  SmplBody& operator=(const SmplBody&) = delete;

  /// Applies shape coefficients; recomputes rest vertices and joints only when they change.
  void setShape(const Betas& betas);
  const Betas& betas() const { return betas_; }

  const BodyModel& model() const { return *model_; }
  const MatrixX3dR& restVertices() const { return V_shaped_; }  ///< V x 3 [m], shaped, zero pose
  const Joints& restJoints() const { return J_rest_; }           ///< 24 x 3 [m]
  const SparseWeights& weights() const { return weights_; }
  bool hasPoseBlendShapes() const { return has_pose_blend_; }

  /// Skeleton for a pose (the pose's betas are ignored: call setShape first).
  Skeleton skeleton(const SmplPose& pose) const { return poseSkeleton(J_rest_, model_->parents, pose); }

  /// Posed vertices into V_out (resized only if needed, no other allocation), pose blend shapes included when
  /// the model has them.
  void posedVertices(const SmplPose& pose, const Skeleton& skeleton, MatrixX3dR& V_out) const;

  /// Adds the pose blend shapes for `pose` to V (V x 3); no-op if the model has none.
  void addPoseBlendShapes(const SmplPose& pose, MatrixX3dR& V) const;

 private:
  std::shared_ptr<const BodyModel> model_;
  Betas betas_ = Betas::Zero();
  MatrixX3dR V_shaped_;
  Joints J_rest_;
  SparseWeights weights_;
  bool has_pose_blend_ = false;
};

}  // namespace gp
