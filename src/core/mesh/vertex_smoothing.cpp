#include "garment_prediction/core/mesh/vertex_smoothing.h"

#include <string>
#include <vector>

#include "garment_prediction/core/util/error.h"

namespace gp {

MatrixX3dR smoothedOverEdges(MatrixX3dR values, const MatrixX3iR& F, int iterations) {
  const int n = static_cast<int>(values.rows());
  if (iterations < 0) throw InputError("smoothedOverEdges: iterations must not be negative");
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= n)) {
    throw InputError("smoothedOverEdges: a face indexes past the " + std::to_string(n) + " vertices' rows");
  }
  std::vector<std::vector<int>> ring(n);
  for (int f = 0; f < F.rows(); ++f) {
    for (int e = 0; e < 3; ++e) {
      ring[F(f, e)].push_back(F(f, (e + 1) % 3));
      ring[F(f, (e + 1) % 3)].push_back(F(f, e));
    }
  }
  MatrixX3dR next = values;
  for (int it = 0; it < iterations; ++it) {
    for (int i = 0; i < n; ++i) {
      if (ring[i].empty()) continue;
      Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
      for (const int j : ring[i]) mean += values.row(j);
      next.row(i) = 0.5 * values.row(i) + 0.5 * mean / static_cast<double>(ring[i].size());
    }
    values.swap(next);
  }
  return values;
}

}  // namespace gp
