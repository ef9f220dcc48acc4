#pragma once
// Internal to ClothSolver: VBD and Newton, still one class sharing one state until each has a class of its own.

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

/// VBD's coarse matrix: each spring's transverse stiffness at least that of this strain, k times it (its Hessian
/// has none at rest length, where the first iterate finds most springs). Without it the coarse step along the
/// out-of-plane modes, resisted by mass and bending alone, was 175 m on a sheet hanging from a held row, its length
/// cut to 2e-6 by its line search, which left the coarse level idle; with it, a hammock's 30 sweeps went from 2.9 to
/// 1.2 mm of Newton's solution of the step (tests).
constexpr double kCoarseTransverseStrain = 1e-4;
/// VBD's sweeps: a vertex's step longer than this fraction of its shortest spring is checked against its own
/// energy and halved (at most kStepHalvings times, else not taken) until it lowers it. The Hessian drops a
/// compressed spring's (negative) transverse stiffness, so a vertex in compression could step centimetres sideways:
/// the sheet held by a row buckled out of its plane, 6.6 cm in one sweep.
constexpr double kStepCheckFraction = 0.1;
constexpr int kStepHalvings = 4;

struct ImplicitState : ImplicitSystem {
  using SpMat = Eigen::SparseMatrix<double>;
  // VBD only.
  MatrixX3dR x_prev;  ///< the iterate before the last (Chebyshev)
  std::vector<int> colour_begin, colour_vertex;  ///< free vertices grouped by colour (CSR)
  MatrixX3dR x_iter;                             ///< the iterate at the start of the current iteration
  ContactPlanes contact;  ///< VBD and Newton
  // VBD's coarse level: aggregates of free vertices (within two rings of a seed), a piecewise-constant prolongation
  // and the Galerkin product of the Hessian at the substep's first iterate, factored per substep.
  std::vector<int> aggregate_of;  ///< per vertex, -1 if pinned
  int aggregates = 0;
  BlockMatrix coarse;  ///< 3 rows per aggregate
  std::vector<int> coarse_vertex_block;              ///< per system row (vertex): its aggregate's diagonal block
  std::vector<std::array<int, 2>> coarse_edge_blocks;  ///< per edge: blocks (A, B) and (B, A) of its aggregates
  std::vector<std::array<int, 16>> coarse_bend_blocks;  ///< per bend: blocks of its vertices' aggregates
  Eigen::SimplicialLDLT<SpMat> coarse_ldlt;
  MatrixX3dR gradient;  ///< per vertex: inertia's, friction's and contact's part of the energy's gradient
  /// The springs and bends the coarse level sees: not those inside one aggregate, whose forces cancel in its sum
  /// (a spring's ends take opposite forces; a bend's weights sum to zero) and whose step is zero, unless one of
  /// their vertices is held this substep (coarse_edges, coarse_bends: the fixed ones, then the held ones' added).
  std::vector<int> coarse_edges_fixed, coarse_bends_fixed, coarse_edges, coarse_bends;
  std::vector<char> edge_inside, bend_inside;  ///< per spring, bend: inside one aggregate (all its vertices free)
  std::vector<char> edge_listed, bend_listed;  ///< marks while the held ones are added
  MatrixX3dR edge_force, bend_force;  ///< per listed spring (at its first end) and bend: its force, for the gradient
  MatrixX3dR bend_curvature;  ///< per bend: sum_j K_j x_j at the current iterate
  /// Per vertex, parallel to bend_inc: what the sweeps and the gradient read of each of its bends.
  struct VertexBend {
    int bend;
    double K;               ///< the vertex's weight in the bend's curvature
    double w;               ///< k_bend K
    double rest_curvature;  ///< the bend's |rest curvature|
  };
  std::vector<VertexBend> vertex_bends;
  /// Per vertex, parallel to edge_inc: the sweeps' read of each of its springs (its other end and rest length), in
  /// one place rather than through the edge list.
  struct VertexSpring {
    int other;
    double rest;
  };
  std::vector<VertexSpring> vertex_springs;
  std::vector<double> step_check_m2;  ///< per vertex: (kStepCheckFraction x its shortest spring)^2 [m^2]
  std::vector<double> bend_hessian;  ///< per vertex: sum of k_bend K^2 over its bends (Gauss-Newton, constant)
  MatrixX3dR prolonged_step;  ///< per vertex: the coarse step of its aggregate (zero if pinned or held)
  Eigen::VectorXd coarse_rhs, coarse_step;  ///< 3 rows per aggregate
  Eigen::VectorXd coarse_force;             ///< minus the gradient summed per aggregate
  Eigen::VectorXd coarse_inv_d;  ///< 1 / the coarse factor's diagonal
  // VBD's Anderson acceleration over the positions as one vector (3 per vertex): the last iterations' changes of
  // residual (result - iterate) and of result, in a ring of anderson_window columns.
  Eigen::MatrixXd anderson_dr, anderson_dg;
  Eigen::VectorXd anderson_r, anderson_r_prev, anderson_g_prev, anderson_plain;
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
  void buildVbd(const ClothState& state);
  void solveVbd(ClothState& state, double h, double u);
  void buildNewton(const ClothState& state);
  void solveNewton(ClothState& state, double h, double u);

  std::unique_ptr<ImplicitState> pd_;
};

}  // namespace gp
