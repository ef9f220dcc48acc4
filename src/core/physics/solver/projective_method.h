#pragma once
// Internal to ClothSolver: the projective method (Bouaziz et al., "Projective Dynamics", 2014, with Wang's 2015
// Chebyshev acceleration; the contract in cloth_solver.h). Each local-global iteration projects every term onto
// its rest state (springs, bending, contact with friction) and solves one prefactored sparse SPD system for all
// vertices; the matrix is refactored when the set of vertices in contact changes.

#include <array>
#include <vector>

#include <Eigen/SparseCholesky>

#include "implicit_system.h"
#include "substep_method.h"

namespace gp {

class ProjectiveMethod final : public SubstepMethod {
 public:
  explicit ProjectiveMethod(const ProjectiveConfig& config) : config_(config) {}
  /// The system matrix (inertia m / h^2, springs, bending's diagonal), its pattern analysed.
  void build(const ClothState& state) override;
  void qualityChanged(const ClothState& state) override { build(state); }  // its matrix holds m / h^2
  void substep(ClothState& state, double h, double u) override;

 private:
  using SpMat = Eigen::SparseMatrix<double>;
  /// The contact set (vertices near a surface where they start or where inertia takes them) and, if it changed,
  /// the matrix with their penalties, refactored.
  void selectContacts(const ClothState& state, double u);
  /// Local: each term's nearest rest state; then the global step's right-hand side, vertex by vertex.
  void localStep(const ClothState& state, double h, double u);
  /// Global: rhs_ solved with the factor into solution_.
  void globalStep(int threads);

  ProjectiveConfig config_;
  ImplicitSystem system_;
  SpMat A0_, A_;               ///< without and with this substep's contact penalties
  std::vector<int> diagonal_;  ///< per row: the index of its diagonal entry in A_'s values
  Eigen::SimplicialLDLT<SpMat> ldlt_;
  std::vector<char> active_, factored_active_;   ///< per vertex: in contact this substep, at the last factorisation
  std::vector<std::array<double, 4>> bend_diagonal_;  ///< per bend: its share D of the matrix's diagonal
  MatrixX3dR p_edge_, p_bend_, p_contact_;  ///< the terms' projections (per edge, bend, vertex)
  MatrixX3dR x_prev_;                       ///< the iterate before the last (Chebyshev)
  Eigen::MatrixXd rhs_, solution_;          ///< rows x 3
  Eigen::VectorXd inv_d_;                   ///< 1 / the factor's diagonal D
  Eigen::MatrixXd work_[2];  ///< the two threads' solves in place: x (rows x 1), y and z (rows x 2)
};

}  // namespace gp
