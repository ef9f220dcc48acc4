#pragma once
// Internal to ClothSolver: the implicit methods' state, projective and VBD (kept out of cloth_solver.h, which many
// files include, with the sparse Cholesky headers it needs).

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>

#include "garment_prediction/core/physics/cloth_solver.h"

namespace gp {

/// The largest collision correction per substep over its duration [m/s], for every method (why: solveCollisions).
constexpr double kMaxCorrectionSpeed = 3.0;
/// The push-out's projections onto the surface of whichever body part a vertex is still inside, at most, after
/// the first push: in a crease between two parts (an arm lowered onto the torso, not facing it enough to pinch),
/// out of one part can be into the other; alternating, each projection leaves the cosine of the crease's angle of
/// the last one's depth. Onto the surface, not the thickness: in a gap narrower than twice the thickness there is
/// no such place, and projections to it went back and forth across the gap.
constexpr int kCreaseProjections = 6;
/// A vertex within this of a collider surface (beyond the thickness) at the substep's start, or predicted to be,
/// takes part in the implicit methods' contact for that substep [m].
constexpr double kContactReachM = 0.005;
/// Chebyshev iterations start after this many plain ones (Wang 2015 waits for the error to settle into its
/// slowest modes before extrapolating along them).
constexpr int kChebyshevDelay = 2;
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
/// Edge stiffness for a zero compliance (inextensible): stiff enough, and the system still well conditioned [N/m].
constexpr double kMaxEdgeStiffness = 1e7;

/// VBD and Newton: the tangential slip speed below which friction is static (IPC's mollifier, Li et al. 2020)
/// [m/s]: the force grows from zero to mu lambda there instead of flipping sign at zero slip. A speed, so that the
/// friction law does not change with the step: as a slip of 1e-4 m per substep (this speed at 4 substeps of a
/// 30 Hz frame) halving the step moved the shirt more from 8 to 16 substeps than from 4 to 8.
constexpr double kFrictionStaticSpeed = 0.012;
/// IPC's smoothed friction potential per unit mu lambda at slip s >= 0 over a substep, with e the static slip
/// (kFrictionStaticSpeed times the substep) [m]: C1, quadratic below e and s - e / 3 beyond.
inline double frictionPotential(double s, double e) { return s < e ? s * s / e - s * s * s / (3 * e * e) : s - e / 3; }
/// Its derivative over s (the force per unit mu lambda and per metre of slip, along the slip) [1/m].
inline double frictionWeight(double s, double e) { return s < e ? 2 / e - s / (e * e) : 1 / s; }

/// A spring k/2 (|d| - rest)^2 between two vertices, d = x_a - x_b, |d| > 0: its gradient at x_a, and its Hessian
/// there, k (dd^T + (1 - rest / |d|)(I - dd^T)) with the compressive part dropped to stay positive.
inline void springTerms(const Eigen::Vector3d& d, double rest, double k, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
  const double len = d.norm(), inv_len = 1.0 / len;  // one division: VBD's sweeps spend much of their time here
  const double transverse = std::max(0.0, 1.0 - rest * inv_len);
  g = (k * (len - rest) * inv_len) * d;
  H.noalias() = (k * (1.0 - transverse) * inv_len * inv_len) * (d * d.transpose());
  H.diagonal().array() += k * transverse;
}

/// The solution of H x = b for a symmetric positive definite 3x3 H (its lower triangle read), by an unrolled
/// Cholesky factorisation: Eigen's LLT of a fixed 3x3 runs its general loop, 6 % of VBD's time. Not finite if H
/// is not positive definite.
inline Eigen::Vector3d solveSpd3(const Eigen::Matrix3d& H, const Eigen::Vector3d& b) {
  const double l00 = std::sqrt(H(0, 0)), i00 = 1.0 / l00;
  const double l10 = H(1, 0) * i00, l20 = H(2, 0) * i00;
  const double l11 = std::sqrt(H(1, 1) - l10 * l10), i11 = 1.0 / l11;
  const double l21 = (H(2, 1) - l20 * l10) * i11;
  const double l22 = std::sqrt(H(2, 2) - l20 * l20 - l21 * l21), i22 = 1.0 / l22;
  const double y0 = b[0] * i00, y1 = (b[1] - l10 * y0) * i11, y2 = (b[2] - l20 * y0 - l21 * y1) * i22;
  const double x2 = y2 * i22, x1 = (y1 - l21 * x2) * i11;
  return {(y0 - l10 * x1 - l20 * x2) * i00, x1, x2};
}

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

/// A symmetric sparse matrix of 3x3 blocks whose pattern is fixed once: blocks are declared (block()), the pattern
/// built (finish()), then each assembly adds to blocks in place, without allocating.
struct BlockMatrix {
  Eigen::SparseMatrix<double> matrix;
  /// Per block: for each of its three columns, the index in the matrix's values of its first row.
  std::vector<std::array<int, 3>> entry;

  /// The block of block rows (ri, rj), declared on first use; -1 if either is negative (a pinned vertex).
  int block(int ri, int rj) {
    if (ri < 0 || rj < 0) return -1;
    const auto [it, added] = index_.try_emplace({ri, rj}, static_cast<int>(blocks_.size()));
    if (added) blocks_.emplace_back(ri, rj);
    return it->second;
  }
  void finish(int block_rows) {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(9 * blocks_.size());
    for (const auto& [ri, rj] : blocks_) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) t.emplace_back(3 * ri + r, 3 * rj + c, 1.0);
      }
    }
    matrix.resize(3 * block_rows, 3 * block_rows);
    matrix.setFromTriplets(t.begin(), t.end());
    matrix.makeCompressed();
    entry.resize(blocks_.size());
    const int* outer = matrix.outerIndexPtr();
    const int* inner = matrix.innerIndexPtr();
    for (size_t k = 0; k < blocks_.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        const int col = 3 * blocks_[k].second + c;
        entry[k][c] = static_cast<int>(std::lower_bound(inner + outer[col], inner + outer[col + 1],
                                                        3 * blocks_[k].first) - inner);
      }
    }
    index_.clear();
    blocks_.clear();
  }
  void setZero() { std::fill(matrix.valuePtr(), matrix.valuePtr() + matrix.nonZeros(), 0.0); }
  void add(int b, const Eigen::Matrix3d& M) {
    if (b < 0) return;
    double* values = matrix.valuePtr();
    for (int c = 0; c < 3; ++c) {
      for (int r = 0; r < 3; ++r) values[entry[b][c] + r] += M(r, c);
    }
  }

 private:
  std::map<std::pair<int, int>, int> index_;
  std::vector<std::pair<int, int>> blocks_;
};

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
  std::vector<double> k_contact;          ///< per vertex: its contact penalty's stiffness [N/m] (VBD, Newton)
  /// Per vertex: its contact force at the end of the last substep [N], friction's normal force in this one.
  std::vector<double> normal_force;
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

}  // namespace gp
