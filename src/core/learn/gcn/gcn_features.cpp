#include "garment_prediction/core/learn/gcn/gcn_features.h"

#include <algorithm>

namespace gp {

namespace {
// SMPL's frame is y up: gravity points along -y.
const Eigen::Vector3f kGravityDir(0.0f, -1.0f, 0.0f);

Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> rotationOf(const BodyFrame& f, int i) {
  return Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(f.rotation.row(i).data());
}
}  // namespace

void makeBodyFrame(GarmentSkinner& skinner, const SmplPose& pose, BodyFrame& out) {
  const Skeleton s = skinner.body().skeleton(pose);
  skinner.skin(pose, s, out.skinned_m);
  const SparseWeights& W = skinner.binding().weights;
  const int n = W.rows();
  if (out.rotation.rows() != n) out.rotation.resize(n, 9);
  for (int i = 0; i < n; ++i) {
    // Blended rotation, then Gram-Schmidt: continuous across weight boundaries, unlike the dominant joint's.
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int k = 0; k < kMaxInfluences; ++k) {
      const double w = W.weight(i, k);
      if (w != 0.0) M += w * s.skinning[W.joint(i, k)].linear();
    }
    Eigen::Vector3d x = M.col(0), y = M.col(1);
    x.normalize();
    y = (y - x.dot(y) * x).normalized();
    const Eigen::Vector3d z = x.cross(y);
    Eigen::Matrix<float, 3, 3, Eigen::RowMajor> R;
    R.col(0) = x.cast<float>();
    R.col(1) = y.cast<float>();
    R.col(2) = z.cast<float>();
    out.rotation.row(i) = Eigen::Map<const Eigen::Matrix<float, 1, 9>>(R.data());
  }
  for (int j = 0; j < kNumJoints; ++j) out.joints_m.row(j) = s.jointPosition(j).transpose().cast<float>();
  out.pelvis_rotation = s.world_T_joint[0].linear().cast<float>();
  out.betas = skinner.body().betas().cast<float>();
}

void residualFromPositions(const BodyFrame& frame, const MatrixX3fR& X_m, MatrixX3fR& r_out) {
  const int n = static_cast<int>(frame.skinned_m.rows());
  if (r_out.rows() != n) r_out.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    r_out.row(i) = (rotationOf(frame, i).transpose() * (X_m.row(i) - frame.skinned_m.row(i)).transpose()).transpose();
  }
}

void positionsFromResidual(const BodyFrame& frame, const MatrixX3fR& r, MatrixX3fR& X_out) {
  const int n = static_cast<int>(frame.skinned_m.rows());
  if (X_out.rows() != n) X_out.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    X_out.row(i) = frame.skinned_m.row(i) + (rotationOf(frame, i) * r.row(i).transpose()).transpose();
  }
}

MatrixX3fR restRelativeToPelvis(const BodyModel& body_model, const TriangleMesh& garment_rest) {
  const Eigen::RowVector3d pelvis = body_model.j_regressor.row(0) * body_model.v_template;
  return (garment_rest.V.rowwise() - pelvis).cast<float>();
}

void garmentFeatures(const BodyFrame& prev, const BodyFrame& cur, const BodyFrame& next, const MatrixX3fR& r_cur,
                     const MatrixX3fR& r_prev, const MatrixX3fR& rest_rel, double fps, float* X_out, int begin,
                     int end) {
  const float f = static_cast<float>(fps);
  for (int i = begin; i < end; ++i) {
    const auto Rt = rotationOf(next, i).transpose();
    float* x = X_out + static_cast<size_t>(i) * kGcnGarmentFeatures;
    Eigen::Map<Eigen::Vector3f>(x + 0) = r_cur.row(i).transpose();
    Eigen::Map<Eigen::Vector3f>(x + 3) = (r_cur.row(i) - r_prev.row(i)).transpose();
    Eigen::Map<Eigen::Vector3f>(x + 6) = f * (Rt * (next.skinned_m.row(i) - cur.skinned_m.row(i)).transpose());
    Eigen::Map<Eigen::Vector3f>(x + 9) = f * (Rt * (cur.skinned_m.row(i) - prev.skinned_m.row(i)).transpose());
    Eigen::Map<Eigen::Vector3f>(x + 12) = Rt * kGravityDir;
    Eigen::Map<Eigen::Vector3f>(x + 15) = rest_rel.row(i).transpose();
  }
}

void jointFeatures(const BodyFrame& prev, const BodyFrame& cur, const BodyFrame& next, double fps, float* X_out) {
  const float f = static_cast<float>(fps);
  const Eigen::Matrix3f Rt = next.pelvis_rotation.transpose();
  for (int j = 0; j < kNumJoints; ++j) {
    float* x = X_out + static_cast<size_t>(j) * kGcnJointFeatures;
    Eigen::Map<Eigen::Vector3f>(x + 0) = Rt * (next.joints_m.row(j) - next.joints_m.row(0)).transpose();
    Eigen::Map<Eigen::Vector3f>(x + 3) = f * (Rt * (next.joints_m.row(j) - cur.joints_m.row(j)).transpose());
    Eigen::Map<Eigen::Vector3f>(x + 6) = f * (Rt * (cur.joints_m.row(j) - prev.joints_m.row(j)).transpose());
    Eigen::Map<Eigen::Vector3f>(x + 9) = Rt * kGravityDir;
  }
}

void historyFeatures(const BodyFrame& next, const JointsF* const* past, int n_lags, float* X_out) {
  const Eigen::Matrix3f Rt = next.pelvis_rotation.transpose();
  for (int l = 0; l < n_lags; ++l) {
    for (int j = 0; j < kNumJoints; ++j) {
      Eigen::Map<Eigen::Vector3f>(X_out + l * kGcnHistoryPerLag + 3 * j) =
          Rt * (next.joints_m.row(j) - past[l]->row(j)).transpose();
    }
  }
}

void historyFeatures(const std::vector<BodyFrame>& body, int next, const std::vector<int>& lags, float* X_out) {
  const JointsF* past[kGcnMaxHistoryLags];
  const int n = static_cast<int>(std::min<size_t>(lags.size(), kGcnMaxHistoryLags));
  for (int l = 0; l < n; ++l) past[l] = &body[std::max(0, next - lags[l])].joints_m;
  historyFeatures(body[next], past, n, X_out);
}

}  // namespace gp
