#include "garment_prediction/core/physics/contour_untangling.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

Eigen::Vector3d faceNormal(const MatrixX3dR& X, const MatrixX3iR& F, int f) {
  const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
  return (b - a).cross(c - a).normalized();
}

/// The contour-shortening direction of edge (a, b) through the face with normal N, over the edge's face `m`.
Eigen::Vector3d shorteningDirection(const MatrixX3dR& X, const MatrixX3iR& F, int a, int b, int m,
                                    const Eigen::Vector3d& N) {
  const Eigen::Vector3d xa = X.row(a);
  const Eigen::Vector3d E = (Eigen::Vector3d(X.row(b)) - xa).normalized();
  const Eigen::Vector3d M = faceNormal(X, F, m);
  const Eigen::Vector3d line = N.cross(M);
  if (!M.allFinite() || line.norm() < 1e-9) return Eigen::Vector3d::Zero();
  Eigen::Vector3d R = line.normalized();
  int opposite = F(m, 0);
  for (int k = 0; k < 3; ++k) {
    if (F(m, k) != a && F(m, k) != b) opposite = F(m, k);
  }
  Eigen::Vector3d inward = Eigen::Vector3d(X.row(opposite)) - xa;
  inward -= inward.dot(E) * E;
  if (R.dot(inward) < 0.0) R = -R;
  const double en = E.dot(N);
  // An edge nearly in the pierced face's plane: the normal term's coefficient bounded (it only turns G to N).
  const double coefficient = std::abs(en) < 1e-9 ? 0.0 : std::clamp(2.0 * E.dot(R) / en, -10.0, 10.0);
  return R - coefficient * N;
}

}  // namespace

int untangleCrossings(MatrixX3dR& X, EdgeFaceCrossings& crossings, const UntangleConfig& config,
                      const std::vector<char>* fixed) {
  if (config.rounds < 1 || !(config.step_m > 0.0)) {
    throw InputError("untangleCrossings: rounds must be positive and the step > 0");
  }
  if (fixed && fixed->size() != static_cast<size_t>(X.rows())) {
    throw InputError("untangleCrossings: the fixed flags are not one per vertex");
  }
  const MatrixX3iR& F = crossings.faces();
  MatrixX3dR push(X.rows(), 3);
  std::vector<char> moved(X.rows(), 0);
  int first = -1;
  for (int round = 0; round < config.rounds; ++round) {
    const std::vector<EdgeFaceCrossing>& found =
        round == 0 ? crossings.find(X, config.threads) : crossings.update(X, moved);
    if (first < 0) first = static_cast<int>(found.size());
    if (found.empty()) break;
    push.setZero();
    for (const EdgeFaceCrossing& c : found) {
      const auto [a, b] = crossings.edges()[c.edge];
      const Eigen::Vector3d N = faceNormal(X, F, c.face);
      if (!N.allFinite()) continue;  // a collapsed face has no side
      Eigen::Vector3d G = Eigen::Vector3d::Zero();
      for (const int m : crossings.edgeFaces()[c.edge]) {
        if (m >= 0) G += shorteningDirection(X, F, a, b, m, N);
      }
      if (G.norm() < 1e-12) continue;
      G.normalize();
      push.row(a) += G.transpose();
      push.row(b) += G.transpose();
      for (int k = 0; k < 3; ++k) push.row(F(c.face, k)) -= G.transpose();
    }
    for (int i = 0; i < X.rows(); ++i) {
      const double norm = push.row(i).norm();
      moved[i] = norm > 0.0 && !(fixed && (*fixed)[i]);
      if (moved[i]) X.row(i) += (config.step_m / std::max(norm, 1.0)) * push.row(i);
    }
  }
  return first;
}

}  // namespace gp
