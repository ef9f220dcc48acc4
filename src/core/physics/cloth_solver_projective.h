#pragma once
// Internal to ClothSolver: the projective method's state (kept out of cloth_solver.h, which many files include,
// with the sparse Cholesky headers it needs).

#include <array>
#include <utility>
#include <vector>

#include <Eigen/SparseCholesky>

#include "garment_prediction/core/physics/cloth_solver.h"

namespace gp {

struct ClothSolver::Projective {
  using SpMat = Eigen::SparseMatrix<double>;
  double h = 0.0;
  double inertia = 0.0;  ///< the inertia term's weight per unit mass, 1/h^2 [1/s^2]
  MatrixX3dR y;          ///< the inertial target
  std::vector<int> row_of;  ///< per vertex: its row in the system, -1 if pinned
  std::vector<int> vertex_of;  ///< per row: its vertex
  SpMat A0, A;                 ///< without and with this substep's contact penalties
  std::vector<int> diagonal;   ///< per row: the index of its diagonal entry in A's values
  Eigen::SimplicialLDLT<SpMat> ldlt;
  std::vector<char> active, factored_active;
  bool factored = false;
  std::vector<double> k_edge, k_bend;
  std::vector<std::array<double, 4>> bend_diagonal;  ///< per bend: its share D of the matrix's diagonal
  MatrixX3dR p_edge, p_bend, p_contact, x_prev;
  /// Per vertex: its edges (index, +1 if it is the edge's first end) and bends (index, slot), CSR.
  std::vector<int> edge_begin, bend_begin;
  std::vector<std::pair<int, int>> edge_inc, bend_inc;
  Eigen::MatrixXd rhs, solution;  ///< rows x 3
};

}  // namespace gp
