// The projective method's substep (projective_method.h).

#include "projective_method.h"

#include <algorithm>
#include <cmath>

#include "contact_planes.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

void ProjectiveMethod::build(const ClothState& state) {
  // The system matrix depends on the rest mesh, the step and which vertices are free: built here, factored per
  // substep only when the set of vertices in contact changed.
  buildImplicitSystem(state, system_);
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int n = static_cast<int>(state.X.rows());
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double h = state.config.frame_dt_s / state.config.substeps;
  const double inv_h2 = 1.0 / (h * h);
  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < rows; ++r) t.emplace_back(r, r, state.mass[system_.vertex_of[r]] * inv_h2);
  for (size_t k = 0; k < edges.size(); ++k) {
    const int ra = system_.row_of[edges[k].a], rb = system_.row_of[edges[k].b];
    const double kk = system_.k_edge;
    if (ra >= 0) t.emplace_back(ra, ra, kk);
    if (rb >= 0) t.emplace_back(rb, rb, kk);
    if (ra >= 0 && rb >= 0) {
      t.emplace_back(ra, rb, -kk);
      t.emplace_back(rb, ra, -kk);
    }
  }
  // Bending by a diagonal D: its couplings reach two rings (in the matrix they made factorising it about three
  // times slower on the 10k shirt), so the matrix holds D = k |K_i| sum_j |K_j| and the right-hand side the
  // rest, Q - D at the current iterate: the same fixed point, and the splitting converges because 2D - Q is
  // positive definite (D dominates Q's rows). D = diag(Q) is not enough: a sliver triangle's cotangents make it
  // diverge (measured on the shipped garments).
  bend_diagonal_.assign(bends.size(), {});
  for (size_t b = 0; b < bends.size(); ++b) {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += std::abs(bends[b].K[i]);
    for (int i = 0; i < 4; ++i) {
      bend_diagonal_[b][i] = system_.k_bend[b] * std::abs(bends[b].K[i]) * sum;
      const int ri = system_.row_of[bends[b].v[i]];
      if (ri >= 0) t.emplace_back(ri, ri, bend_diagonal_[b][i]);
    }
  }
  A0_.resize(rows, rows);
  A0_.setFromTriplets(t.begin(), t.end());
  A0_.makeCompressed();
  A_ = A0_;
  diagonal_ = diagonalEntries(A_);
  ldlt_.analyzePattern(A_);
  active_.assign(n, 0);
  factored_active_.clear();  // factored before the first substep
  p_edge_.setZero(edges.size(), 3);
  p_bend_.setZero(bends.size(), 3);
  p_contact_.setZero(n, 3);
  rhs_.setZero(rows, 3);
  solution_.setZero(rows, 3);
  work_[0].setZero(rows, 1);
  work_[1].setZero(rows, 2);
}

void ProjectiveMethod::substep(ClothState& state, double h, double u) {
  MatrixX3dR& P = state.P;
  const int rows = static_cast<int>(system_.vertex_of.size());
  selectContacts(state, u);
  // P holds the inertial prediction y (and the pins' targets): the first iterate, and the inertia term's target.
  system_.y = P;
  x_prev_ = P;
  double omega = 1.0;
  const double rho = config_.chebyshev_rho;
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    localStep(state, h, u);
    globalStep(state.threads);
    // Chebyshev: x_{k+1} = omega (x^_{k+1} - x_{k-1}) + x_{k-1}.
    if (rho > 0 && it >= kChebyshevDelay) {
      omega = it == kChebyshevDelay ? 2.0 / (2.0 - rho * rho) : 4.0 / (4.0 - rho * rho * omega);
    }
    double moved = 0.0;
#pragma omp parallel for schedule(static) num_threads(state.threads) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = system_.vertex_of[r];
      const Eigen::RowVector3d next = omega * (solution_.row(r) - x_prev_.row(i)) + x_prev_.row(i);
      moved = std::max(moved, (next - P.row(i)).norm());
      x_prev_.row(i) = P.row(i);
      P.row(i) = next;
    }
    state.residual_m = moved;
  }
  if (!state.tracking.empty()) solveTracking(state, u);
  pushOutLateContacts(state, system_.vertex_of, nullptr, active_, h, u);
}

void ProjectiveMethod::selectContacts(const ClothState& state, double u) {
  const MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double reach = state.material.thickness_m + kContactReachM;
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int r = 0; r < rows; ++r) {
    const int i = system_.vertex_of[r];
    Eigen::Vector3d p, n, m;
    const double d = std::min(contactProjection(state, i, P.row(i).transpose(), u, p, n, m),
                              contactProjection(state, i, X.row(i).transpose(), u, p, n, m));
    active_[i] = d < reach;
  }
  if (active_ != factored_active_) {  // also before the first factorisation (factored_active_ is empty)
    std::copy(A0_.valuePtr(), A0_.valuePtr() + A0_.nonZeros(), A_.valuePtr());
    for (int r = 0; r < rows; ++r) {
      if (active_[system_.vertex_of[r]]) A_.valuePtr()[diagonal_[r]] += config_.contact_stiffness_n_m;
    }
    ldlt_.factorize(A_);
    if (ldlt_.info() != Eigen::Success) throw InputError("projective solver: the system matrix is not positive definite");
    inv_d_ = ldlt_.vectorD().cwiseInverse();  // vectorD() returns a copy: once per factorisation
    factored_active_ = active_;
  }
}

void ProjectiveMethod::localStep(const ClothState& state, double h, double u) {
  const MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const MatrixX3dR& y = system_.y;
  const Eigen::VectorXd& mass = state.mass;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double w_contact = config_.contact_stiffness_n_m;
  const double mu = state.material.friction;
#pragma omp parallel num_threads(state.threads)
  {
#pragma omp for schedule(static) nowait
    for (size_t k = 0; k < edges.size(); ++k) {
      const Eigen::Vector3d d = P.row(edges[k].a) - P.row(edges[k].b);
      const double len = d.norm();
      p_edge_.row(k) = (len > 1e-12 ? edges[k].rest / len : 1.0) * d.transpose();
    }
#pragma omp for schedule(static) nowait
    for (size_t b = 0; b < bends.size(); ++b) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) c += bends[b].K[j] * P.row(bends[b].v[j]).transpose();
      const double len = c.norm();
      p_bend_.row(b) = (len > 1e-12 ? bends[b].rest_curvature / len : 0.0) * c.transpose();
    }
#pragma omp for schedule(static)
    for (int r = 0; r < rows; ++r) {
      const int i = system_.vertex_of[r];
      if (!active_[i]) continue;
      Eigen::Vector3d p, n = Eigen::Vector3d::UnitY(), m = Eigen::Vector3d::Zero();
      const Eigen::Vector3d x = P.row(i).transpose();
      contactProjection(state, i, x, u, p, n, m);
      // Coulomb friction in the same target: the tangential move relative to the surface is cut by mu times
      // the normal push, so the penalty's tangential force is at most mu times its normal force (and sticks
      // below). Applied after the solve instead, from unconverged normal forces, it tore the shirt (README).
      const double push = std::abs((p - x).dot(n));
      if (push > 0.0 && mu > 0.0) {
        Eigen::Vector3d slide = (x - X.row(i).transpose()) - m;
        slide -= slide.dot(n) * n;
        const double len = slide.norm();
        if (len > 1e-15) p -= std::min(1.0, mu * push / len) * slide;
      }
      p_contact_.row(i) = p.transpose();
    }
    // The right-hand side, vertex by vertex (pinned neighbours move to it).
#pragma omp for schedule(static)
    for (int r = 0; r < rows; ++r) {
      const int i = system_.vertex_of[r];
      Eigen::RowVector3d b = mass[i] * inv_h2 * y.row(i);
      for (int k = system_.edge_begin[i]; k < system_.edge_begin[i + 1]; ++k) {
        const auto [e, sign] = system_.edge_inc[k];
        b += (sign * system_.k_edge) * p_edge_.row(e);
        const int other = sign > 0 ? edges[e].b : edges[e].a;
        if (system_.row_of[other] < 0) b += system_.k_edge * P.row(other);
      }
      for (int k = system_.bend_begin[i]; k < system_.bend_begin[i + 1]; ++k) {
        const auto [bi, slot] = system_.bend_inc[k];
        const ClothBend& bend = bends[bi];
        b += (system_.k_bend[bi] * bend.K[slot]) * p_bend_.row(bi);
        for (int j = 0; j < 4; ++j) b -= (system_.k_bend[bi] * bend.K[slot] * bend.K[j]) * P.row(bend.v[j]);
        b += bend_diagonal_[bi][slot] * P.row(i);
      }
      if (active_[i]) b += w_contact * p_contact_.row(i);
      rhs_.row(r) = b;
    }
  }
}

void ProjectiveMethod::globalStep(int threads) {
  // The three coordinates are independent systems with one matrix: x on one thread, y and z on the other.
  // The factor's steps one by one, in place in a buffer (SimplicialLDLT::solve allocates a temporary).
#pragma omp parallel for schedule(static) num_threads(threads > 1 ? 2 : 1)
  for (int part = 0; part < 2; ++part) {
    const int first = part == 0 ? 0 : 1, count = part == 0 ? 1 : 2;
    Eigen::MatrixXd& w = work_[part];
    w = ldlt_.permutationP() * rhs_.middleCols(first, count);
    ldlt_.matrixL().solveInPlace(w);
    w.array().colwise() *= inv_d_.array();
    ldlt_.matrixU().solveInPlace(w);
    solution_.middleCols(first, count) = ldlt_.permutationPinv() * w;
  }
}

}  // namespace gp
