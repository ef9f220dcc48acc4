#pragma once
// Internal to ClothSolver: Newton, still in the transitional class until it has one of its own.

#include <array>
#include <utility>
#include <vector>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include <memory>

#include "solver/contact_planes.h"
#include "solver/implicit_system.h"
#include "solver/substep_method.h"

namespace gp {

struct ImplicitState : ImplicitSystem {
  using SpMat = Eigen::SparseMatrix<double>;
  ContactPlanes contact;
  // Newton only: the whole Hessian over the free vertices, 3 rows each.
  BlockMatrix hessian;
  std::vector<int> diagonal_block;                 ///< per system row (vertex): its diagonal block
  std::vector<std::array<int, 2>> edge_blocks;     ///< per edge: blocks (a, b) and (b, a), -1 if an end is pinned
  std::vector<std::array<int, 16>> bend_blocks;    ///< per bend: blocks (i, j) of its four vertices, -1 if pinned
  Eigen::CholmodSupernodalLLT<SpMat> newton_llt;
  Eigen::VectorXd newton_gradient, newton_step;
  MatrixX3dR newton_trial;
};

class ImplicitMethods final : public SubstepMethod {
 public:
  void build(const ClothState& state) override;
  void substep(ClothState& state, double h, double u) override;
  const std::vector<char>* held() const override;

 private:
  void buildNewton(const ClothState& state);
  void solveNewton(ClothState& state, double h, double u);

  std::unique_ptr<ImplicitState> pd_;
};

}  // namespace gp
