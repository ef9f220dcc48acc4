#pragma once
// A fixed linear map from the vertices of one mesh to the points of another: each target point is an affine
// combination (weights summing to 1) of a few source vertices. Barycentric coordinates on a source face are the
// 3-weight case. Positions, skinning weights, labels and errors all transfer with the same rows.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Rows in compressed form: target point i = sum_k weight[k] * source[index[k]] for k in [row_start[i], row_start[i+1]).
struct MeshTransfer {
  int num_sources = 0;
  std::vector<int> row_start = {0};  ///< #rows + 1
  std::vector<int> index;
  std::vector<double> weight;

  int rows() const { return static_cast<int>(row_start.size()) - 1; }
  void addRow(const std::vector<std::pair<int, double>>& entries);

  /// out = this * in, in: num_sources x C, out: rows() x C (resized; sums in double). Throws InputError if in does
  /// not have num_sources rows.
  template <typename In, typename Out>
  void apply(const In& in, Out& out) const;

  /// Throws InputError unless `source_rows` == num_sources.
  void checkSources(long source_rows) const;

  /// Per source vertex, the sum of its weights over all rows (num_sources): how many target points it carries. The
  /// shares sum to rows() (every row sums to 1).
  Eigen::VectorXd sourceShares() const;
};

/// Throws InputError naming the row unless every index is in [0, num_sources), every weight finite and every row's
/// weights sum to 1 within 1e-9. `what` names the map in the message.
void validateTransfer(const MeshTransfer& transfer, int expected_rows, const std::string& what);

/// Barycentric coordinates of each point of P (#P x 3 [m]) at its closest point on `mesh` (CGAL AABB tree): one row of
/// 3 weights on the vertices of the closest face. With normals N (#P x 3, unit, or empty), a point takes the closest
/// face whose normal does not oppose its own (dot >= 0) among the faces within `search_m` of the closest distance,
/// and the closest face only if there is none: where two layers of cloth lie closer than the meshes differ (a folded
/// collar), a point then stays on its own layer. The mesh must be valid (validateMesh).
MeshTransfer closestPointTransfer(const TriangleMesh& mesh, const MatrixX3dR& P, const MatrixX3dR& N = MatrixX3dR(),
                                  double search_m = 0.0);

template <typename In, typename Out>
void MeshTransfer::apply(const In& in, Out& out) const {
  checkSources(in.rows());
  out.resize(rows(), in.cols());
  Eigen::RowVectorXd sum(in.cols());
  for (int i = 0; i < rows(); ++i) {
    sum.setZero();
    for (int k = row_start[i]; k < row_start[i + 1]; ++k) sum += weight[k] * in.row(index[k]).template cast<double>();
    out.row(i) = sum.template cast<typename Out::Scalar>();
  }
}

}  // namespace gp
