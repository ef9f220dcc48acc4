#include "garment_prediction/core/body/smpl_body.h"

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/body/rotation.h"

namespace gp {

Skeleton poseSkeleton(const Joints& J_rest, const std::array<int, kNumJoints>& parents, const SmplPose& pose) {
  Skeleton s;
  for (int j = 0; j < kNumJoints; ++j) {
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = axisAngleToMatrix(pose.jointAxisAngle(j));
    const int p = parents[j];
    if (p < 0) {
      local.translation() = J_rest.row(j).transpose() + pose.trans_m;
      s.world_T_joint[j] = local;
    } else {
      local.translation() = (J_rest.row(j) - J_rest.row(p)).transpose();
      s.world_T_joint[j] = s.world_T_joint[p] * local;
    }
    s.skinning[j] = s.world_T_joint[j] * Eigen::Translation3d(-J_rest.row(j).transpose());
  }
  return s;
}

Eigen::Matrix<double, kPoseFeatureDim, 1> poseFeature(const SmplPose& pose) {
  Eigen::Matrix<double, kPoseFeatureDim, 1> f;
  for (int j = 1; j < kNumJoints; ++j) {
    const Eigen::Matrix3d R = axisAngleToMatrix(pose.jointAxisAngle(j)) - Eigen::Matrix3d::Identity();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) f[9 * (j - 1) + 3 * r + c] = R(r, c);
    }
  }
  return f;
}

SmplBody::SmplBody(std::shared_ptr<const BodyModel> model) : model_(std::move(model)) {
  if (!model_) throw InputError("SmplBody needs a body model");
  validateBodyModel(*model_);
  weights_ = sparsifyWeights(model_->weights);
  has_pose_blend_ = model_->hasPoseBlendShapes();
  V_shaped_ = model_->v_template;
  J_rest_ = model_->j_regressor * V_shaped_;
}

void SmplBody::setShape(const Betas& betas) {
  if (betas == betas_) return;
  betas_ = betas;
  const Eigen::VectorXd offsets = model_->shapedirs * betas_;
  V_shaped_ = model_->v_template + Eigen::Map<const MatrixX3dR>(offsets.data(), model_->numVertices(), 3);
  J_rest_ = model_->j_regressor * V_shaped_;
}

void SmplBody::addPoseBlendShapes(const SmplPose& pose, MatrixX3dR& V) const {
  if (!has_pose_blend_) return;
  Eigen::Map<Eigen::VectorXd> flat(V.data(), V.size());
  flat.noalias() += model_->posedirs * poseFeature(pose);
}

void SmplBody::posedVertices(const SmplPose& pose, const Skeleton& skeleton, MatrixX3dR& V_out) const {
  // In place: each output row depends only on the same input row, so no scratch mesh is needed.
  V_out = V_shaped_;
  addPoseBlendShapes(pose, V_out);
  skinLinearBlend(V_out, weights_, skeleton.skinning, V_out);
}

}  // namespace gp
