// The projective method of ClothSolver (cloth_solver.h): one implicit-Euler substep as local-global iterations.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cloth_solver_projective.h"
#include "solver/cloth_state.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

SolverMethod parseSolverMethod(const std::string& name) {
  if (name == "xpbd") return SolverMethod::kXpbd;
  if (name == "projective") return SolverMethod::kProjective;
  if (name == "vbd") return SolverMethod::kVbd;
  if (name == "newton") return SolverMethod::kNewton;
  throw InputError("solver: unknown method '" + name + "' (xpbd, projective, vbd, newton)");
}

const char* solverMethodName(SolverMethod method) {
  switch (method) {
    case SolverMethod::kXpbd: return "xpbd";
    case SolverMethod::kProjective: return "projective";
    case SolverMethod::kVbd: return "vbd";
    case SolverMethod::kNewton: return "newton";
  }
  return "?";
}

void ImplicitMethods::build(const ClothState& state) {
  // The system matrix depends on the rest mesh, the step and which vertices are free: built here, factored per
  // substep only when the set of vertices in contact changed.
  pd_ = std::make_unique<ImplicitState>();
  ImplicitState& pd = *pd_;
  buildImplicitSystem(state, pd);
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const Eigen::VectorXd& mass = state.mass;
  const int n = static_cast<int>(state.X.rows());
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double h = state.config.frame_dt_s / state.config.substeps;
  const double inv_h2 = 1.0 / (h * h);
  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < rows; ++r) t.emplace_back(r, r, mass[pd.vertex_of[r]] * inv_h2);
  for (size_t k = 0; k < edges.size(); ++k) {
    const int ra = pd.row_of[edges[k].a], rb = pd.row_of[edges[k].b];
    const double kk = pd.k_edge;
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
  pd.bend_diagonal.assign(bends.size(), {});
  for (size_t b = 0; b < bends.size(); ++b) {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += std::abs(bends[b].K[i]);
    for (int i = 0; i < 4; ++i) {
      pd.bend_diagonal[b][i] = pd.k_bend[b] * std::abs(bends[b].K[i]) * sum;
      const int ri = pd.row_of[bends[b].v[i]];
      if (ri >= 0) t.emplace_back(ri, ri, pd.bend_diagonal[b][i]);
    }
  }
  if (state.config.method == SolverMethod::kVbd || state.config.method == SolverMethod::kNewton) {
    // Both minimise one energy with one contact model (contact_planes.h; the projective method's global solve
    // does not need the penalty raised to the springs' stiffness).
    initContactPlanes(state, pd.k_edge, state.config.contact_stiffness_n_m, pd.contact);
    if (state.config.method == SolverMethod::kVbd) {
      buildVbd(state);
    } else {
      buildNewton(state);
    }
    t.clear();
  }
  pd.A0.resize(rows, rows);
  pd.A0.setFromTriplets(t.begin(), t.end());
  pd.A0.makeCompressed();
  pd.A = pd.A0;
  pd.diagonal = diagonalEntries(pd.A);
  if (state.config.method == SolverMethod::kProjective) pd.ldlt.analyzePattern(pd.A);
  pd.active.assign(n, 0);
  pd.p_edge.setZero(edges.size(), 3);
  pd.p_bend.setZero(bends.size(), 3);
  pd.p_contact.setZero(n, 3);
  pd.rhs.setZero(rows, 3);
  pd.solution.setZero(rows, 3);
  pd.work[0].setZero(rows, 1);
  pd.work[1].setZero(rows, 2);
}

void ImplicitMethods::qualityChanged(const ClothState& state) {
  if (state.config.method == SolverMethod::kProjective) build(state);  // its matrix holds m / h^2
}

void ImplicitMethods::substep(ClothState& state, double h, double u) {
  if (state.config.method == SolverMethod::kVbd) {
    solveVbd(state, h, u);
  } else if (state.config.method == SolverMethod::kNewton) {
    solveNewton(state, h, u);
  } else {
    solveProjective(state, h, u);
  }
}

const std::vector<char>* ImplicitMethods::held() const {
  return pd_->contact.held.empty() ? nullptr : &pd_->contact.held;  // only VBD and Newton hold
}

void ImplicitMethods::solveProjective(ClothState& state, double h, double u) {
  ImplicitState& pd = *pd_;
  MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const Eigen::VectorXd& mass = state.mass;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double w_contact = state.config.contact_stiffness_n_m;
  const double reach = state.material.thickness_m + kContactReachM;
  const double mu = state.material.friction;
  // Contact set: vertices near a surface where they start or where inertia takes them.
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int r = 0; r < rows; ++r) {
    const int i = pd.vertex_of[r];
    Eigen::Vector3d p, n, m;
    const double d = std::min(contactProjection(state, i, P.row(i).transpose(), u, p, n, m),
                              contactProjection(state, i, X.row(i).transpose(), u, p, n, m));
    pd.active[i] = d < reach;
  }
  if (pd.active != pd.factored_active) {  // also before the first factorisation (factored_active is empty)
    std::copy(pd.A0.valuePtr(), pd.A0.valuePtr() + pd.A0.nonZeros(), pd.A.valuePtr());
    for (int r = 0; r < rows; ++r) {
      if (pd.active[pd.vertex_of[r]]) pd.A.valuePtr()[pd.diagonal[r]] += w_contact;
    }
    pd.ldlt.factorize(pd.A);
    if (pd.ldlt.info() != Eigen::Success) throw InputError("projective solver: the system matrix is not positive definite");
    pd.inv_d = pd.ldlt.vectorD().cwiseInverse();  // vectorD() returns a copy: once per factorisation
    pd.factored_active = pd.active;
  }
  // P holds the inertial prediction y (and the pins' targets): the first iterate, and the inertia term's target.
  pd.y = P;
  const MatrixX3dR& y = pd.y;
  pd.x_prev = P;
  double omega = 1.0;
  const double rho = state.config.chebyshev_rho;
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    // Local: each term's nearest rest state.
#pragma omp parallel num_threads(state.threads)
    {
#pragma omp for schedule(static) nowait
      for (size_t k = 0; k < edges.size(); ++k) {
        const Eigen::Vector3d d = P.row(edges[k].a) - P.row(edges[k].b);
        const double len = d.norm();
        pd.p_edge.row(k) = (len > 1e-12 ? edges[k].rest / len : 1.0) * d.transpose();
      }
#pragma omp for schedule(static) nowait
      for (size_t b = 0; b < bends.size(); ++b) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int j = 0; j < 4; ++j) c += bends[b].K[j] * P.row(bends[b].v[j]).transpose();
        const double len = c.norm();
        pd.p_bend.row(b) = (len > 1e-12 ? bends[b].rest_curvature / len : 0.0) * c.transpose();
      }
#pragma omp for schedule(static)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (!pd.active[i]) continue;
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
        pd.p_contact.row(i) = p.transpose();
      }
      // Global: the right-hand side, vertex by vertex (pinned neighbours move to it).
#pragma omp for schedule(static)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        Eigen::RowVector3d b = mass[i] * inv_h2 * y.row(i);
        for (int k = pd.edge_begin[i]; k < pd.edge_begin[i + 1]; ++k) {
          const auto [e, sign] = pd.edge_inc[k];
          b += (sign * pd.k_edge) * pd.p_edge.row(e);
          const int other = sign > 0 ? edges[e].b : edges[e].a;
          if (pd.row_of[other] < 0) b += pd.k_edge * P.row(other);
        }
        for (int k = pd.bend_begin[i]; k < pd.bend_begin[i + 1]; ++k) {
          const auto [bi, slot] = pd.bend_inc[k];
          const ClothBend& bend = bends[bi];
          b += (pd.k_bend[bi] * bend.K[slot]) * pd.p_bend.row(bi);
          for (int j = 0; j < 4; ++j) b -= (pd.k_bend[bi] * bend.K[slot] * bend.K[j]) * P.row(bend.v[j]);
          b += pd.bend_diagonal[bi][slot] * P.row(i);
        }
        if (pd.active[i]) b += w_contact * pd.p_contact.row(i);
        pd.rhs.row(r) = b;
      }
    }
    // The three coordinates are independent systems with one matrix: x on one thread, y and z on the other.
    // The factor's steps one by one, in place in a buffer (SimplicialLDLT::solve allocates a temporary).
#pragma omp parallel for schedule(static) num_threads(state.threads > 1 ? 2 : 1)
    for (int part = 0; part < 2; ++part) {
      const int first = part == 0 ? 0 : 1, count = part == 0 ? 1 : 2;
      Eigen::MatrixXd& w = pd.work[part];
      w = pd.ldlt.permutationP() * pd.rhs.middleCols(first, count);
      pd.ldlt.matrixL().solveInPlace(w);
      w.array().colwise() *= pd.inv_d.array();
      pd.ldlt.matrixU().solveInPlace(w);
      pd.solution.middleCols(first, count) = pd.ldlt.permutationPinv() * w;
    }
    // Chebyshev: x_{k+1} = omega (x^_{k+1} - x_{k-1}) + x_{k-1}.
    if (rho > 0 && it >= kChebyshevDelay) {
      omega = it == kChebyshevDelay ? 2.0 / (2.0 - rho * rho) : 4.0 / (4.0 - rho * rho * omega);
    }
    double moved = 0.0;
#pragma omp parallel for schedule(static) num_threads(state.threads) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      const Eigen::RowVector3d next = omega * (pd.solution.row(r) - pd.x_prev.row(i)) + pd.x_prev.row(i);
      moved = std::max(moved, (next - P.row(i)).norm());
      pd.x_prev.row(i) = P.row(i);
      P.row(i) = next;
    }
    state.residual_m = moved;
  }
  if (!state.tracking.empty()) solveTracking(state, u);
  pushOutLateContacts(state, pd.vertex_of, nullptr, pd.active, h, u);
}

}  // namespace gp
