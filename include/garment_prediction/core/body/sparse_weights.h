#pragma once
// Skinning weights kept as the few largest per vertex: the real-time skinning loop reads 4 joints, not 24.

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

constexpr int kMaxInfluences = 4;

/// Per vertex: up to 4 joints and weights (rows sum to 1; unused slots have weight 0, joint 0).
struct SparseWeights {
  Eigen::Matrix<int, Eigen::Dynamic, kMaxInfluences, Eigen::RowMajor> joint;
  Eigen::Matrix<double, Eigen::Dynamic, kMaxInfluences, Eigen::RowMajor> weight;
  int rows() const { return static_cast<int>(joint.rows()); }
};

/// Keeps the 4 largest weights of each row of W (#V x 24) and renormalizes them.
SparseWeights sparsifyWeights(const Eigen::MatrixXd& W);

/// Linear blend skinning: V_out.row(i) = sum_k w_ik * skinning[j_ik] * V_rest.row(i).
/// V_out must already have V_rest's shape (no allocation here); it may be V_rest itself (each row is read before
/// it is written). Float output for messages.
template <typename OutMatrix>
void skinLinearBlend(const MatrixX3dR& V_rest, const SparseWeights& W,
                     const std::array<Eigen::Isometry3d, kNumJoints>& skinning, OutMatrix& V_out) {
  using Scalar = typename OutMatrix::Scalar;
  const int n = static_cast<int>(V_rest.rows());
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 3, 4> M = W.weight(i, 0) * skinning[W.joint(i, 0)].matrix().template topRows<3>();
    for (int k = 1; k < kMaxInfluences; ++k) {
      const double w = W.weight(i, k);
      if (w != 0.0) M.noalias() += w * skinning[W.joint(i, k)].matrix().template topRows<3>();
    }
    const Eigen::Vector3d p = M.template leftCols<3>() * V_rest.row(i).transpose() + M.col(3);
    V_out.row(i) = p.transpose().template cast<Scalar>();
  }
}

}  // namespace gp
