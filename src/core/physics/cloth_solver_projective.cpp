// The projective method of ClothSolver (cloth_solver.h): one implicit-Euler substep as local-global iterations.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cloth_solver_projective.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

ClothSolver::~ClothSolver() = default;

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

void ClothSolver::buildImplicit() {
  // The system matrix depends on the rest mesh, the step and which vertices are free: built here, factored per
  // substep only when the set of vertices in contact changed.
  if (config_.method == SolverMethod::kXpbd) return;
  pd_ = std::make_unique<Implicit>();
  Implicit& pd = *pd_;
  const int n = static_cast<int>(X_.rows());
  const double h = config_.frame_dt_s / config_.substeps;
  const double inv_h2 = 1.0 / (h * h);
  pd.row_of.assign(n, -1);
  pd.vertex_of.clear();
  for (int v = 0; v < n; ++v) {
    if (inv_mass_[v] != 0.0) {
      pd.row_of[v] = static_cast<int>(pd.vertex_of.size());
      pd.vertex_of.push_back(v);
    }
  }
  const int rows = static_cast<int>(pd.vertex_of.size());
  pd.k_edge = 1.0 / std::max(material_.stretch_compliance, 1.0 / kMaxEdgeStiffness);
  pd.k_bend.resize(bends_.size());
  for (size_t b = 0; b < bends_.size(); ++b) pd.k_bend[b] = 1.0 / bends_[b].compliance;
  // Incidences, so that each vertex gathers its right-hand side alone (parallel, in a fixed order).
  auto csr = [n](std::vector<int>& begin, std::vector<std::pair<int, int>>& inc, const auto& each) {
    begin.assign(n + 1, 0);
    each([&](int v, int, int) { ++begin[v + 1]; });
    for (int v = 0; v < n; ++v) begin[v + 1] += begin[v];
    inc.resize(begin[n]);
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    each([&](int v, int index, int tag) { inc[fill[v]++] = {index, tag}; });
  };
  csr(pd.edge_begin, pd.edge_inc, [&](const auto& add) {
    for (size_t k = 0; k < edges_.size(); ++k) {
      add(edges_[k].a, static_cast<int>(k), 1);
      add(edges_[k].b, static_cast<int>(k), -1);
    }
  });
  csr(pd.bend_begin, pd.bend_inc, [&](const auto& add) {
    for (size_t b = 0; b < bends_.size(); ++b) {
      for (int i = 0; i < 4; ++i) add(bends_[b].v[i], static_cast<int>(b), i);
    }
  });
  std::vector<Eigen::Triplet<double>> t;
  for (int r = 0; r < rows; ++r) t.emplace_back(r, r, mass_[pd.vertex_of[r]] * inv_h2);
  for (size_t k = 0; k < edges_.size(); ++k) {
    const int ra = pd.row_of[edges_[k].a], rb = pd.row_of[edges_[k].b];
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
  pd.bend_diagonal.assign(bends_.size(), {});
  for (size_t b = 0; b < bends_.size(); ++b) {
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += std::abs(bends_[b].K[i]);
    for (int i = 0; i < 4; ++i) {
      pd.bend_diagonal[b][i] = pd.k_bend[b] * std::abs(bends_[b].K[i]) * sum;
      const int ri = pd.row_of[bends_[b].v[i]];
      if (ri >= 0) t.emplace_back(ri, ri, pd.bend_diagonal[b][i]);
    }
  }
  if (config_.method == SolverMethod::kVbd || config_.method == SolverMethod::kNewton) {
    // Both minimise one energy with one contact model: the planes per vertex, and a penalty at least as stiff as
    // the vertex's springs (a local step weighs the contact against them alone: with the default 1e7 N/m edges a
    // 2000 N/m penalty let a sheet sink through a ball; the projective method's global solve does not need it).
    pd.plane_normal.setZero(n, 3);
    pd.plane_motion.setZero(n, 3);
    pd.plane_offset.assign(n, 0.0);
    pd.k_contact.assign(n, 0.0);
    pd.normal_force.assign(n, 0.0);
    for (const Edge& e : edges_) pd.k_contact[e.a] += pd.k_edge, pd.k_contact[e.b] += pd.k_edge;
    for (double& k : pd.k_contact) k = std::max(k, config_.contact_stiffness_n_m);
    if (config_.method == SolverMethod::kVbd) {
      buildVbd();
    } else {
      buildNewton();
    }
    t.clear();
  }
  pd.A0.resize(rows, rows);
  pd.A0.setFromTriplets(t.begin(), t.end());
  pd.A0.makeCompressed();
  pd.A = pd.A0;
  pd.diagonal = diagonalEntries(pd.A);
  if (config_.method == SolverMethod::kProjective) pd.ldlt.analyzePattern(pd.A);
  pd.active.assign(n, 0);
  pd.held.assign(n, 0);  // only VBD holds
  pd.p_edge.setZero(edges_.size(), 3);
  pd.p_bend.setZero(bends_.size(), 3);
  pd.p_contact.setZero(n, 3);
  pd.rhs.setZero(rows, 3);
  pd.solution.setZero(rows, 3);
  pd.work[0].setZero(rows, 1);
  pd.work[1].setZero(rows, 2);
}

double ClothSolver::contactProjection(int i, const Eigen::Vector3d& x, double u, Eigen::Vector3d& p,
                                      Eigen::Vector3d& normal, Eigen::Vector3d& motion) const {
  // Every collider in turn, as the XPBD response does; returns the smallest distance to a surface (-inf for a
  // pinched vertex, which is always held) and leaves p on the free side, thickness away.
  const double thickness = material_.thickness_m;
  double nearest = std::numeric_limits<double>::infinity();
  p = x;
  auto push = [&](double d, const Eigen::Vector3d& n, const Eigen::Vector3d& m) {
    if (d < nearest) {
      nearest = d;
      normal = n;
      motion = m;
    }
    if (d < thickness) p += (thickness - d) * n;
  };
  for (const PlaneCollider& pl : planes_) push(pl.normal.dot(p) - pl.offset_m, pl.normal, Eigen::Vector3d::Zero());
  for (const SphereCollider& s : spheres_) {
    double d;
    Eigen::Vector3d n, m;
    if (sphereContact(s, p, u, d, n, m)) push(d, n, m);
  }
  BodyContact contact;
  if (body_ && body_->query(i, p, contact)) {
    if (contact.pinched) {
      p -= contact.distance_m * contact.normal;  // onto the mid-surface between the two parts
      nearest = -std::numeric_limits<double>::infinity();
      normal = contact.normal;
      motion = contact.surface_motion_m;
    } else {
      push(contact.distance_m, contact.normal, contact.surface_motion_m);
    }
  }
  return nearest;
}

bool ClothSolver::nearestSurface(int i, const Eigen::Vector3d& x, double u, double& d, Eigen::Vector3d& n,
                                 Eigen::Vector3d& m, double& o) const {
  d = std::numeric_limits<double>::infinity();
  auto add = [&](double dist, const Eigen::Vector3d& normal, const Eigen::Vector3d& motion) {
    if (dist < d) d = dist, n = normal, m = motion, o = normal.dot(x) - dist;
  };
  for (const PlaneCollider& pl : planes_) add(pl.normal.dot(x) - pl.offset_m, pl.normal, Eigen::Vector3d::Zero());
  for (const SphereCollider& s : spheres_) {
    double dist;
    Eigen::Vector3d normal, motion;
    if (sphereContact(s, x, u, dist, normal, motion)) add(dist, normal, motion);
  }
  if (body_) {
    std::array<BodyContact, BodyCollider::kMaxParts> parts;
    const int found = body_->queryParts(i, x, parts);
    for (int k = 0; k < found; ++k) add(parts[k].distance_m, parts[k].normal, parts[k].surface_motion_m);
  }
  return std::isfinite(d);
}

void ClothSolver::solveProjective(double h, double u) {
  Implicit& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double w_contact = config_.contact_stiffness_n_m;
  const double reach = material_.thickness_m + kContactReachM;
  const double mu = material_.friction;
  // Contact set: vertices near a surface where they start or where inertia takes them.
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int r = 0; r < rows; ++r) {
    const int i = pd.vertex_of[r];
    Eigen::Vector3d p, n, m;
    const double d = std::min(contactProjection(i, P_.row(i).transpose(), u, p, n, m),
                              contactProjection(i, X_.row(i).transpose(), u, p, n, m));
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
  // P_ holds the inertial prediction y (and the pins' targets): the first iterate, and the inertia term's target.
  pd.y = P_;
  const MatrixX3dR& y = pd.y;
  pd.x_prev = P_;
  double omega = 1.0;
  const double rho = config_.chebyshev_rho;
  for (int it = 0; it < config_.stretch_iterations; ++it) {
    // Local: each term's nearest rest state.
#pragma omp parallel num_threads(threads_)
    {
#pragma omp for schedule(static) nowait
      for (size_t k = 0; k < edges_.size(); ++k) {
        const Eigen::Vector3d d = P_.row(edges_[k].a) - P_.row(edges_[k].b);
        const double len = d.norm();
        pd.p_edge.row(k) = (len > 1e-12 ? edges_[k].rest / len : 1.0) * d.transpose();
      }
#pragma omp for schedule(static) nowait
      for (size_t b = 0; b < bends_.size(); ++b) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int j = 0; j < 4; ++j) c += bends_[b].K[j] * P_.row(bends_[b].v[j]).transpose();
        const double len = c.norm();
        pd.p_bend.row(b) = (len > 1e-12 ? bends_[b].rest_curvature / len : 0.0) * c.transpose();
      }
#pragma omp for schedule(static)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (!pd.active[i]) continue;
        Eigen::Vector3d p, n = Eigen::Vector3d::UnitY(), m = Eigen::Vector3d::Zero();
        const Eigen::Vector3d x = P_.row(i).transpose();
        contactProjection(i, x, u, p, n, m);
        // Coulomb friction in the same target: the tangential move relative to the surface is cut by mu times
        // the normal push, so the penalty's tangential force is at most mu times its normal force (and sticks
        // below). Applied after the solve instead, from unconverged normal forces, it tore the shirt (README).
        const double push = std::abs((p - x).dot(n));
        if (push > 0.0 && mu > 0.0) {
          Eigen::Vector3d slide = (x - X_.row(i).transpose()) - m;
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
        Eigen::RowVector3d b = mass_[i] * inv_h2 * y.row(i);
        for (int k = pd.edge_begin[i]; k < pd.edge_begin[i + 1]; ++k) {
          const auto [e, sign] = pd.edge_inc[k];
          b += (sign * pd.k_edge) * pd.p_edge.row(e);
          const int other = sign > 0 ? edges_[e].b : edges_[e].a;
          if (pd.row_of[other] < 0) b += pd.k_edge * P_.row(other);
        }
        for (int k = pd.bend_begin[i]; k < pd.bend_begin[i + 1]; ++k) {
          const auto [bi, slot] = pd.bend_inc[k];
          const Bend& bend = bends_[bi];
          b += (pd.k_bend[bi] * bend.K[slot]) * pd.p_bend.row(bi);
          for (int j = 0; j < 4; ++j) b -= (pd.k_bend[bi] * bend.K[slot] * bend.K[j]) * P_.row(bend.v[j]);
          b += pd.bend_diagonal[bi][slot] * P_.row(i);
        }
        if (pd.active[i]) b += w_contact * pd.p_contact.row(i);
        pd.rhs.row(r) = b;
      }
    }
    // The three coordinates are independent systems with one matrix: x on one thread, y and z on the other.
    // The factor's steps one by one, in place in a buffer (SimplicialLDLT::solve allocates a temporary).
#pragma omp parallel for schedule(static) num_threads(threads_ > 1 ? 2 : 1)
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
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      const Eigen::RowVector3d next = omega * (pd.solution.row(r) - pd.x_prev.row(i)) + pd.x_prev.row(i);
      moved = std::max(moved, (next - P_.row(i)).norm());
      pd.x_prev.row(i) = P_.row(i);
      P_.row(i) = next;
    }
    residual_m_ = moved;
  }
  if (!tracking_.empty()) solveTracking(u);
  pushOutLateContacts(h, u);
}

void ClothSolver::pushOutLateContacts(double h, double u) {
  Implicit& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double max_correction = kMaxCorrectionSpeed * h;
  int late = 0;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(+ : late)
  for (int r = 0; r < rows; ++r) {
    const int i = pd.vertex_of[r];
    if (pd.held[i]) continue;
    Eigen::Vector3d p, n, m;
    const Eigen::Vector3d x = P_.row(i).transpose();
    const double d = contactProjection(i, x, u, p, n, m);
    if (d < 0.0 && std::isfinite(d)) {
      // Then out of whichever part it is still inside (kCreaseProjections). Without, 42 vertices of the long
      // sleeves on CMU 01_01 stayed more than 2 mm inside an arm or the torso after the push-out (README, "Creases").
      for (int k = 0; body_ && k < kCreaseProjections; ++k) {
        std::array<BodyContact, BodyCollider::kMaxParts> parts;
        const int found = body_->queryParts(i, p, parts);
        const BodyContact* deepest = nullptr;
        for (int j = 0; j < found; ++j) {
          if (parts[j].distance_m < 0.0 && (!deepest || parts[j].distance_m < deepest->distance_m)) deepest = &parts[j];
        }
        if (!deepest) break;
        p -= deepest->distance_m * deepest->normal;
      }
      const Eigen::Vector3d push = p - x;
      const double len = push.norm();
      P_.row(i) += (len > max_correction ? max_correction / len : 1.0) * push.transpose();
      if (!pd.active[i]) ++late;
    }
  }
  late_contacts_ += late;
}

}  // namespace gp
