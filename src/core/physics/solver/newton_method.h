#pragma once
// Internal to ClothSolver: Newton's method on VBD's energy (the contract in cloth_solver.h) — VBD's contact planes,
// held vertices and friction — by global Newton steps: the whole Hessian (projected springs, Gauss-Newton bending,
// penalty and friction blocks) factored by CHOLMOD's supernodal Cholesky every iteration, and a backtracking line
// search on the energy. A reference for VBD's per-step error, not a real-time method.

#include <array>
#include <vector>

#include <Eigen/CholmodSupport>

#include "contact_planes.h"
#include "implicit_system.h"
#include "substep_method.h"

namespace gp {

class NewtonMethod final : public SubstepMethod {
 public:
  explicit NewtonMethod(const NewtonConfig& config) : config_(config) {}
  /// The Hessian's pattern (a 3x3 block per free vertex, per edge between two free vertices and per pair of free
  /// vertices in a bending stencil), analysed.
  void build(const ClothState& state) override;
  void substep(ClothState& state, double h, double u) override;
  const std::vector<char>* held() const override { return &contact_.held; }

 private:
  using SpMat = Eigen::SparseMatrix<double>;
  /// The gradient and the Hessian at state.P.
  void assemble(const ClothState& state, double h);
  /// Backtracking along step_ from state.P until the energy falls enough (Armijo); false if no step length does.
  bool lineSearch(ClothState& state, double h);

  NewtonConfig config_;
  ImplicitSystem system_;
  ContactPlanes contact_;
  BlockMatrix hessian_;                             ///< 3 rows per free vertex
  std::vector<int> diagonal_block_;                 ///< per system row (vertex): its diagonal block
  std::vector<std::array<int, 2>> edge_blocks_;     ///< per edge: blocks (a, b) and (b, a), -1 if an end is pinned
  std::vector<std::array<int, 16>> bend_blocks_;    ///< per bend: blocks (i, j) of its four vertices, -1 if pinned
  Eigen::CholmodSupernodalLLT<SpMat> llt_;
  Eigen::VectorXd gradient_, step_;  ///< 3 rows per free vertex
  MatrixX3dR trial_;                 ///< the line search's positions (#V x 3), swapped with state.P when accepted
};

}  // namespace gp
