// ClothSolver's Vertex Block Descent method (the contract: cloth_solver.h).

#include <algorithm>
#include <cmath>
#include <set>

#include "cloth_solver_projective.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
/// Tangential slip below which lagged friction acts as a stiff spring instead of a constant force [m per substep]
/// (IPC's mollifier width): static friction holds without the force flipping sign at zero slip.
constexpr double kFrictionSlipM = 1e-4;
}  // namespace

void ClothSolver::buildVbd() {
  // Greedy colouring in vertex order of the graph whose edges join vertices sharing an edge or a bending stencil:
  // a colour's vertices read only other colours' positions, so they update in parallel, in any order, exactly.
  Implicit& pd = *pd_;
  const int n = static_cast<int>(X_.rows());
  std::vector<std::set<int>> neighbours(n);
  for (const Edge& e : edges_) {
    neighbours[e.a].insert(e.b);
    neighbours[e.b].insert(e.a);
  }
  for (const Bend& b : bends_) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        if (i != j) neighbours[b.v[i]].insert(b.v[j]);
      }
    }
  }
  std::vector<int> colour(n, -1);
  int colours = 0;
  for (int v = 0; v < n; ++v) {
    std::vector<char> used(neighbours[v].size() + 1, 0);
    for (const int w : neighbours[v]) {
      if (colour[w] >= 0 && colour[w] < static_cast<int>(used.size())) used[colour[w]] = 1;
    }
    int c = 0;
    while (used[c]) ++c;
    colour[v] = c;
    colours = std::max(colours, c + 1);
  }
  pd.colour_begin.assign(colours + 1, 0);
  for (int v = 0; v < n; ++v) {
    if (inv_mass_[v] != 0.0) ++pd.colour_begin[colour[v] + 1];
  }
  for (int c = 0; c < colours; ++c) pd.colour_begin[c + 1] += pd.colour_begin[c];
  pd.colour_vertex.resize(pd.colour_begin[colours]);
  std::vector<int> fill(pd.colour_begin.begin(), pd.colour_begin.end() - 1);
  for (int v = 0; v < n; ++v) {
    if (inv_mass_[v] != 0.0) pd.colour_vertex[fill[colour[v]]++] = v;
  }
  // Aggregates for the coarse level: seeds in vertex order, each taking the unassigned free vertices within two
  // rings of it (about 19 vertices on a regular mesh: ~530 aggregates on the 10k shirt).
  pd.aggregate_of.assign(n, -1);
  pd.aggregates = 0;
  std::vector<std::vector<int>> ring(n);
  for (const Edge& e : edges_) {
    ring[e.a].push_back(e.b);
    ring[e.b].push_back(e.a);
  }
  for (int v = 0; v < n; ++v) {
    if (inv_mass_[v] == 0.0 || pd.aggregate_of[v] >= 0) continue;
    const int a = pd.aggregates++;
    pd.aggregate_of[v] = a;
    std::vector<int> frontier = {v};
    for (int depth = 0; depth < 2; ++depth) {
      std::vector<int> next;
      for (const int u : frontier) {
        for (const int w : ring[u]) {
          if (inv_mass_[w] != 0.0 && pd.aggregate_of[w] < 0) pd.aggregate_of[w] = a, next.push_back(w);
        }
      }
      frontier.swap(next);
    }
  }
  const double h = config_.frame_dt_s / config_.substeps;
  std::vector<Eigen::Triplet<double>> t;
  for (int v = 0; v < n; ++v) {
    if (pd.aggregate_of[v] >= 0) t.emplace_back(pd.aggregate_of[v], pd.aggregate_of[v], mass_[v] / (h * h));
  }
  for (const Edge& e : edges_) {
    const int a = pd.aggregate_of[e.a], b = pd.aggregate_of[e.b];
    if (a >= 0) t.emplace_back(a, a, pd.k_edge);
    if (b >= 0) t.emplace_back(b, b, pd.k_edge);
    if (a >= 0 && b >= 0) {
      t.emplace_back(a, b, -pd.k_edge);
      t.emplace_back(b, a, -pd.k_edge);
    }
  }
  pd.coarse0.resize(pd.aggregates, pd.aggregates);
  pd.coarse0.setFromTriplets(t.begin(), t.end());
  pd.coarse0.makeCompressed();
  pd.coarse = pd.coarse0;
  pd.coarse_diagonal = diagonalEntries(pd.coarse);
  pd.coarse_ldlt.analyzePattern(pd.coarse);
  pd.gradient.setZero(n, 3);
  pd.coarse_rhs.setZero(pd.aggregates, 3);
  pd.coarse_step.setZero(pd.aggregates, 3);
  pd.plane_normal.setZero(n, 3);
  pd.plane_motion.setZero(n, 3);
  pd.plane_offset.assign(n, 0.0);
  pd.x_iter.setZero(n, 3);
  pd.x_prev.setZero(n, 3);
}

void ClothSolver::solveVbd(double h, double u) {
  Implicit& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double kc = config_.contact_stiffness_n_m;
  const double thickness = material_.thickness_m;
  const double reach = thickness + kContactReachM;
  const double mu = material_.friction;
  // Contact planes where each vertex starts the substep or where inertia takes it (the nearer), linearised once,
  // as the penalty's set is. Each body part is a surface of its own. Cloth between two is held where it is with
  // hold_pinched (moved with the parts; the torn edges near closing arms went from 1,132 % to 192 %), never on their
  // mid-surface as XPBD holds it (a shirt tore, 48 % mean strain over 60 frames); against both surfaces at once it
  // was squeezed out faster (README).
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int r = 0; r < rows; ++r) {
    const int i = pd.vertex_of[r];
    BodyContact pinch;
    pd.held[i] = config_.hold_pinched && body_ && body_->query(i, X_.row(i).transpose(), pinch) && pinch.pinched;
    if (pd.held[i]) {
      pd.active[i] = 0;
      P_.row(i) = X_.row(i) + pinch.surface_motion_m.transpose();
      continue;
    }
    Eigen::Vector3d n, m, n2, m2;
    double d, o, d2, o2;
    nearestSurface(i, P_.row(i).transpose(), u, d, n, m, o);  // d = inf if there is none
    if (nearestSurface(i, X_.row(i).transpose(), u, d2, n2, m2, o2) && d2 < d) d = d2, n = n2, m = m2, o = o2;
    pd.active[i] = d < reach;
    if (pd.active[i]) {
      pd.plane_normal.row(i) = n.transpose();
      pd.plane_motion.row(i) = m.transpose();
      pd.plane_offset[i] = o;
    }
  }
  // At least as stiff as the vertex's springs: a local step weighs the contact against them alone (with the default
  // 1e7 N/m edges a 2000 N/m penalty let a sheet sink through a ball; the projective method's global solve does
  // not need it).
  const auto contactStiffness = [&](int i) {
    return std::max(kc, (pd.edge_begin[i + 1] - pd.edge_begin[i]) * pd.k_edge);
  };
  // The coarse matrix with this substep's contact stiffness on its diagonal.
  const bool coarse = config_.coarse_correction && pd.aggregates > 0;
  if (coarse) {
    std::copy(pd.coarse0.valuePtr(), pd.coarse0.valuePtr() + pd.coarse0.nonZeros(), pd.coarse.valuePtr());
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      if (pd.active[i]) pd.coarse.valuePtr()[pd.coarse_diagonal[pd.aggregate_of[i]]] += contactStiffness(i);
    }
    pd.coarse_ldlt.factorize(pd.coarse);
    if (pd.coarse_ldlt.info() != Eigen::Success) throw InputError("vbd: the coarse matrix is not positive definite");
    pd.coarse_inv_d = pd.coarse_ldlt.vectorD().cwiseInverse();
  }
  pd.y = P_;
  const MatrixX3dR& y = pd.y;
  pd.x_prev = P_;
  double omega = 1.0;
  const double rho = config_.chebyshev_rho;
  // The energy's gradient and (positive) Hessian at vertex i, the other vertices held: inertia, incident springs
  // and bending, the contact plane's penalty and friction.
  const auto vertexTerms = [&](int i, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const Eigen::Vector3d x = P_.row(i).transpose();
    g = mass_[i] * inv_h2 * (x - y.row(i).transpose());
    H = mass_[i] * inv_h2 * Eigen::Matrix3d::Identity();
    for (int e = pd.edge_begin[i]; e < pd.edge_begin[i + 1]; ++e) {
      const auto [edge, sign] = pd.edge_inc[e];
      const int other = sign > 0 ? edges_[edge].b : edges_[edge].a;
      const Eigen::Vector3d d = x - P_.row(other).transpose();
      const double len = d.norm();
      if (len < 1e-12) continue;
      const Eigen::Vector3d dir = d / len;
      const double rest = edges_[edge].rest;
      g += pd.k_edge * (len - rest) * dir;
      // The spring's Hessian k (dd^T + (1 - l0/l)(I - dd^T)), its compressive part dropped to stay positive.
      const Eigen::Matrix3d ddt = dir * dir.transpose();
      H += pd.k_edge * (ddt + std::max(0.0, 1.0 - rest / len) * (Eigen::Matrix3d::Identity() - ddt));
    }
    for (int b = pd.bend_begin[i]; b < pd.bend_begin[i + 1]; ++b) {
      const auto [bi, slot] = pd.bend_inc[b];
      const Bend& bend = bends_[bi];
      Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) curvature += bend.K[j] * P_.row(bend.v[j]).transpose();
      const double len = curvature.norm();
      const Eigen::Vector3d target = (len > 1e-12 ? bend.rest_curvature / len : 0.0) * curvature;
      const double w = pd.k_bend[bi] * bend.K[slot];
      g += w * (curvature - target);
      H.diagonal().array() += w * bend.K[slot];  // Gauss-Newton: k K_slot^2 I
    }
    if (pd.active[i]) {
      const Eigen::Vector3d n = pd.plane_normal.row(i).transpose();
      const double depth = thickness - (n.dot(x) - pd.plane_offset[i]);
      if (depth > 0.0) {
        const double k = contactStiffness(i);
        const double lambda = k * depth;
        g -= lambda * n;
        H += k * n * n.transpose();
        if (mu > 0.0) {
          // Lagged Coulomb friction: a tangential spring whose force reaches mu lambda at kFrictionSlipM.
          Eigen::Vector3d slide = x - X_.row(i).transpose() - pd.plane_motion.row(i).transpose();
          slide -= slide.dot(n) * n;
          const double w = mu * lambda / std::max(slide.norm(), kFrictionSlipM);
          g += w * slide;
          H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
        }
      }
    }
  };
  const int colours = static_cast<int>(pd.colour_begin.size()) - 1;
  for (int it = 0; it < config_.stretch_iterations; ++it) {
    pd.x_iter = P_;
    for (int c = 0; c < colours; ++c) {
#pragma omp parallel for schedule(static) num_threads(threads_)
      for (int k = pd.colour_begin[c]; k < pd.colour_begin[c + 1]; ++k) {
        const int i = pd.colour_vertex[k];
        if (pd.held[i]) continue;
        Eigen::Vector3d g;
        Eigen::Matrix3d H;
        vertexTerms(i, g, H);
        const Eigen::Vector3d dx = -H.ldlt().solve(g);
        if (dx.allFinite()) P_.row(i) += dx.transpose();
      }
    }
    if (coarse) {
      // Coarse correction: the fine gradient summed per aggregate, one solve with the Galerkin matrix, the step
      // added to every vertex of the aggregate (the next sweep smooths it). It carries support across the cloth,
      // which a sweep moves a few rings.
#pragma omp parallel for schedule(static) num_threads(threads_)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        Eigen::Matrix3d H;
        if (!pd.held[i]) vertexTerms(i, g, H);
        pd.gradient.row(i) = g.transpose();
      }
      pd.coarse_rhs.setZero();
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        pd.coarse_rhs.row(pd.aggregate_of[i]) -= pd.gradient.row(i);
      }
      // The factor's steps in place (SimplicialLDLT::solve allocates a temporary).
      pd.coarse_step = pd.coarse_ldlt.permutationP() * pd.coarse_rhs;
      pd.coarse_ldlt.matrixL().solveInPlace(pd.coarse_step);
      pd.coarse_step.array().colwise() *= pd.coarse_inv_d.array();
      pd.coarse_ldlt.matrixU().solveInPlace(pd.coarse_step);
      pd.coarse_rhs = pd.coarse_ldlt.permutationPinv() * pd.coarse_step;
      pd.coarse_step.swap(pd.coarse_rhs);
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (!pd.held[i]) P_.row(i) += pd.coarse_step.row(pd.aggregate_of[i]);
      }
    }
    // Chebyshev: x_{k+1} = omega (x^_{k+1} - x_{k-1}) + x_{k-1}; not over the coarse correction, with which it
    // diverged on stiff cloth (a 1e7 N/m sheet thrown 10 cm up off a ball; fine with rho = 0).
    if (rho > 0 && !coarse && it >= kChebyshevDelay) {
      omega = it == kChebyshevDelay ? 2.0 / (2.0 - rho * rho) : 4.0 / (4.0 - rho * rho * omega);
    }
    double moved = 0.0;
#pragma omp parallel for schedule(static) num_threads(threads_) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      if (pd.held[i]) continue;
      const Eigen::RowVector3d next = omega * (P_.row(i) - pd.x_prev.row(i)) + pd.x_prev.row(i);
      moved = std::max(moved, (next - pd.x_iter.row(i)).norm());
      pd.x_prev.row(i) = pd.x_iter.row(i);
      P_.row(i) = next;
    }
    residual_m_ = moved;
  }
  if (!tracking_.empty()) solveTracking(u);
  pushOutLateContacts(h, u);
}

}  // namespace gp
