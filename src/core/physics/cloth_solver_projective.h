#pragma once
// Internal to ClothSolver: the implicit methods' state, projective and VBD (kept out of cloth_solver.h, which many
// files include, with the sparse Cholesky headers it needs).

#include <array>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>

#include "garment_prediction/core/physics/cloth_solver.h"

namespace gp {

/// The largest collision correction per substep over its duration [m/s], for every method (why: solveCollisions).
constexpr double kMaxCorrectionSpeed = 3.0;
/// A vertex within this of a collider surface (beyond the thickness) at the substep's start, or predicted to be,
/// takes part in the implicit methods' contact for that substep [m].
constexpr double kContactReachM = 0.005;
/// Chebyshev iterations start after this many plain ones (Wang 2015 waits for the error to settle into its
/// slowest modes before extrapolating along them).
constexpr int kChebyshevDelay = 2;
/// Edge stiffness for a zero compliance (inextensible): stiff enough, and the system still well conditioned [N/m].
constexpr double kMaxEdgeStiffness = 1e7;

/// Per column of a compressed sparse matrix: the index of its diagonal entry in the values (for updating it in place).
inline std::vector<int> diagonalEntries(const Eigen::SparseMatrix<double>& A) {
  std::vector<int> out(A.cols(), -1);
  for (int c = 0; c < A.cols(); ++c) {
    for (int k = A.outerIndexPtr()[c]; k < A.outerIndexPtr()[c + 1]; ++k) {
      if (A.innerIndexPtr()[k] == c) out[c] = k;
    }
  }
  return out;
}

struct ClothSolver::Implicit {
  using SpMat = Eigen::SparseMatrix<double>;
  MatrixX3dR y;  ///< the inertial target
  std::vector<int> row_of;  ///< per vertex: its row in the system, -1 if pinned
  std::vector<int> vertex_of;  ///< per row: its vertex
  SpMat A0, A;                 ///< without and with this substep's contact penalties
  std::vector<int> diagonal;   ///< per row: the index of its diagonal entry in A's values
  Eigen::SimplicialLDLT<SpMat> ldlt;
  std::vector<char> held;  ///< per vertex: VBD holds it (pinched at the substep's start, moved with the body)
  std::vector<char> active, factored_active;  ///< per vertex: in contact this substep, at the last factorisation
  double k_edge = 0.0;                        ///< spring stiffness of every edge [N/m]
  std::vector<double> k_bend;
  std::vector<std::array<double, 4>> bend_diagonal;  ///< per bend: its share D of the matrix's diagonal
  MatrixX3dR p_edge, p_bend, p_contact, x_prev;
  /// Per vertex: its edges (index, +1 if it is the edge's first end) and bends (index, slot), CSR.
  std::vector<int> edge_begin, bend_begin;
  std::vector<std::pair<int, int>> edge_inc, bend_inc;
  Eigen::MatrixXd rhs, solution;  ///< rows x 3
  Eigen::VectorXd inv_d;          ///< 1 / the factor's diagonal D
  Eigen::MatrixXd work[2];        ///< the two threads' solves in place: x (rows x 1), y and z (rows x 2)
  // VBD only.
  std::vector<int> colour_begin, colour_vertex;  ///< free vertices grouped by colour (CSR)
  MatrixX3dR x_iter;                             ///< the iterate at the start of the current iteration
  MatrixX3dR plane_normal, plane_motion;  ///< per vertex in contact: its nearest surface, at the substep's start
  std::vector<double> plane_offset;       ///< n . x on the plane
  // VBD's coarse level: aggregates of free vertices (within two rings of a seed), a piecewise-constant prolongation
  // and the Galerkin product of an isotropic Hessian (inertia, edge springs, contact), factored per substep.
  std::vector<int> aggregate_of;  ///< per vertex, -1 if pinned
  int aggregates = 0;
  SpMat coarse0, coarse;
  std::vector<int> coarse_diagonal;  ///< per aggregate: its diagonal entry in coarse's values
  Eigen::SimplicialLDLT<SpMat> coarse_ldlt;
  MatrixX3dR gradient;
  Eigen::MatrixXd coarse_rhs, coarse_step;
  Eigen::VectorXd coarse_inv_d;  ///< 1 / the coarse factor's diagonal
};

}  // namespace gp
