#pragma once
// Internal to ClothSolver: what the implicit methods (projective, VBD, Newton) share. They minimise one
// implicit-Euler energy per substep over the free vertices — inertia m / (2 h^2) |x - y|^2 about the inertial
// target y, springs k/2 (|x_a - x_b| - rest)^2 on the edges, bending k_bend/2 (|sum_j K_j x_j| - rest)^2, and
// contact — with the terms below, the free vertices' rows and incidences, and (VBD and Newton) the energy itself.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/SparseCore>

#include "cloth_state.h"
#include "contact_planes.h"

namespace gp {

/// Chebyshev iterations start after this many plain ones (Wang 2015 waits for the error to settle into its
/// slowest modes before extrapolating along them).
constexpr int kChebyshevDelay = 2;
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

/// The sum of term(k) over k in [0, n), in a fixed number of chunks added in order: the same bits on any number of
/// threads (the solver's thread count follows the load, and reruns must repeat bit for bit).
template <class Term>
double orderedSum(int n, int threads, const Term& term) {
  constexpr int kChunks = 64;
  std::array<double, kChunks> part{};
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int c = 0; c < kChunks; ++c) {
    double sum = 0.0;
    for (int k = static_cast<int>(int64_t{n} * c / kChunks); k < int64_t{n} * (c + 1) / kChunks; ++k) sum += term(k);
    part[c] = sum;
  }
  double sum = 0.0;
  for (const double p : part) sum += p;
  return sum;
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
  /// add(b, s I), without the zeros.
  void addScaledIdentity(int b, double s) {
    if (b < 0) return;
    double* values = matrix.valuePtr();
    for (int c = 0; c < 3; ++c) values[entry[b][c] + c] += s;
  }

 private:
  std::map<std::pair<int, int>, int> index_;
  std::vector<std::pair<int, int>> blocks_;
};

/// The free vertices as the rows of an implicit method's system, the terms' stiffnesses, and per vertex its
/// incident edges and bends: the prologue every implicit method builds from the rest constraints and the pins.
struct ImplicitSystem {
  std::vector<int> row_of;     ///< per vertex: its row in the system, -1 if pinned
  std::vector<int> vertex_of;  ///< per row: its vertex
  double k_edge = 0.0;         ///< spring stiffness of every edge: 1 / stretch_compliance, at most kMaxEdgeStiffness [N/m]
  std::vector<double> k_bend;  ///< per bend: 1 / its compliance
  /// Per vertex: its edges (index, +1 if it is the edge's first end) and bends (index, slot), CSR; in a fixed order,
  /// so that each vertex gathers its terms alone (in parallel) to the same bits.
  std::vector<int> edge_begin, bend_begin;
  std::vector<std::pair<int, int>> edge_inc, bend_inc;
  MatrixX3dR y;  ///< the inertial target of the current substep (the prediction state.P holds on entry) [m]
};

/// The system of the state's free vertices (inv_mass != 0) and constraints.
void buildImplicitSystem(const ClothState& state, ImplicitSystem& system);

/// VBD's and Newton's energy over a substep of length h at positions x (#V x 3): inertia about system.y, springs,
/// bending, the contact penalty where a vertex is past its plane and friction's potential; held vertices left out.
double implicitEnergy(const ClothState& state, const ImplicitSystem& system, const ContactPlanes& contact,
                      const MatrixX3dR& x, double h);
/// Its terms of vertex i alone, at position x: inertia, the contact penalty and friction's potential.
double vertexEnergy(const ClothState& state, const ImplicitSystem& system, const ContactPlanes& contact, int i,
                    const Eigen::Vector3d& x, double h);

}  // namespace gp
