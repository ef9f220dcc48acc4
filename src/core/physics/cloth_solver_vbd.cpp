// ClothSolver's Vertex Block Descent method (the contract: cloth_solver.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include "cloth_solver_projective.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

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
  // The coarse Hessian's pattern: 3x3 blocks between aggregates joined by an edge or a bending stencil.
  const auto aggregateRow = [&](int v) { return pd.row_of[v] >= 0 ? pd.aggregate_of[v] : -1; };
  pd.coarse_vertex_block.resize(pd.vertex_of.size());
  for (size_t r = 0; r < pd.vertex_of.size(); ++r) {
    const int a = pd.aggregate_of[pd.vertex_of[r]];
    pd.coarse_vertex_block[r] = pd.coarse.block(a, a);
  }
  pd.coarse_edge_blocks.resize(edges_.size());
  for (size_t e = 0; e < edges_.size(); ++e) {
    const int a = aggregateRow(edges_[e].a), b = aggregateRow(edges_[e].b);
    pd.coarse_edge_blocks[e] = {pd.coarse.block(a, b), pd.coarse.block(b, a)};
  }
  pd.coarse_bend_blocks.resize(bends_.size());
  for (size_t b = 0; b < bends_.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        pd.coarse_bend_blocks[b][4 * i + j] = pd.coarse.block(aggregateRow(bends_[b].v[i]), aggregateRow(bends_[b].v[j]));
      }
    }
  }
  pd.edge_inside.assign(edges_.size(), 0);
  pd.coarse_edges_fixed.clear();
  for (size_t e = 0; e < edges_.size(); ++e) {
    const int a = aggregateRow(edges_[e].a);
    pd.edge_inside[e] = a >= 0 && a == aggregateRow(edges_[e].b);
    if (!pd.edge_inside[e]) pd.coarse_edges_fixed.push_back(static_cast<int>(e));
  }
  pd.bend_inside.assign(bends_.size(), 0);
  pd.coarse_bends_fixed.clear();
  for (size_t b = 0; b < bends_.size(); ++b) {
    const Bend& bend = bends_[b];
    const int a = aggregateRow(bend.v[0]);
    bool inside = a >= 0;
    double sum = 0.0, size = 0.0;
    for (int j = 0; j < 4; ++j) {
      inside = inside && aggregateRow(bend.v[j]) == a;
      sum += bend.K[j];
      size += std::abs(bend.K[j]);
    }
    pd.bend_inside[b] = inside && std::abs(sum) <= 1e-12 * size;
    if (!pd.bend_inside[b]) pd.coarse_bends_fixed.push_back(static_cast<int>(b));
  }
  pd.edge_listed.assign(edges_.size(), 0);
  pd.bend_listed.assign(bends_.size(), 0);
  pd.coarse_edges.reserve(edges_.size());  // (the held vertices' are added per substep, without allocating)
  pd.coarse_bends.reserve(bends_.size());
  pd.coarse.finish(pd.aggregates);
  pd.coarse_ldlt.analyzePattern(pd.coarse.matrix);
  pd.vertex_springs.resize(pd.edge_inc.size());
  for (size_t k = 0; k < pd.edge_inc.size(); ++k) {
    const auto [e, sign] = pd.edge_inc[k];
    pd.vertex_springs[k] = {sign > 0 ? edges_[e].b : edges_[e].a, edges_[e].rest};
  }
  pd.step_check_m2.assign(n, std::numeric_limits<double>::infinity());
  for (int v = 0; v < n; ++v) {
    for (int k = pd.edge_begin[v]; k < pd.edge_begin[v + 1]; ++k) {
      const double check = kStepCheckFraction * pd.vertex_springs[k].rest;
      pd.step_check_m2[v] = std::min(pd.step_check_m2[v], check * check);
    }
  }
  pd.vertex_bends.resize(pd.bend_inc.size());
  pd.bend_hessian.assign(n, 0.0);
  for (int v = 0; v < n; ++v) {
    for (int k = pd.bend_begin[v]; k < pd.bend_begin[v + 1]; ++k) {
      const auto [bi, slot] = pd.bend_inc[k];
      const double K = bends_[bi].K[slot];
      pd.vertex_bends[k] = {bi, K, pd.k_bend[bi] * K, bends_[bi].rest_curvature};
      pd.bend_hessian[v] += pd.k_bend[bi] * K * K;
    }
  }
  pd.gradient.setZero(n, 3);
  pd.edge_force.setZero(edges_.size(), 3);
  pd.bend_force.setZero(bends_.size(), 3);
  pd.bend_curvature.setZero(bends_.size(), 3);
  pd.prolonged_step.setZero(n, 3);
  pd.coarse_rhs.setZero(3 * pd.aggregates);
  pd.coarse_step.setZero(3 * pd.aggregates);
  pd.coarse_force.setZero(3 * pd.aggregates);
  pd.x_iter.setZero(n, 3);
  pd.x_prev.setZero(n, 3);
  const int window = config_.anderson_window;
  pd.anderson_dr.setZero(window > 0 ? 3 * n : 0, window);
  pd.anderson_dg.setZero(window > 0 ? 3 * n : 0, window);
  for (Eigen::VectorXd* v : {&pd.anderson_r, &pd.anderson_r_prev, &pd.anderson_g_prev, &pd.anderson_plain}) {
    v->setZero(window > 0 ? 3 * n : 0);
  }
}

double ClothSolver::vertexEnergy(int i, const Eigen::Vector3d& x, double h) const {
  const Implicit& pd = *pd_;
  const double inv_h2 = 1.0 / (h * h);
  double e = 0.5 * mass_[i] * inv_h2 * (x - pd.y.row(i).transpose()).squaredNorm();
  if (pd.active[i]) {
    const Eigen::Vector3d n = pd.plane_normal.row(i).transpose();
    const double depth = material_.thickness_m - (n.dot(x) - pd.plane_offset[i]);
    if (depth > 0.0) e += 0.5 * pd.k_contact[i] * depth * depth;
    Eigen::Vector3d slide = x - X_.row(i).transpose() - pd.plane_motion.row(i).transpose();
    slide -= slide.dot(n) * n;
    e += material_.friction * pd.normal_force[i] * frictionPotential(slide.norm(), kFrictionStaticSpeed * h);
  }
  return e;
}

double ClothSolver::implicitEnergy(const MatrixX3dR& x, double h) const {
  const Implicit& pd = *pd_;
  const double vertices = orderedSum(static_cast<int>(pd.vertex_of.size()), threads_, [&](int r) {
    const int i = pd.vertex_of[r];
    return pd.held[i] ? 0.0 : vertexEnergy(i, x.row(i).transpose(), h);
  });
  const double springs = orderedSum(static_cast<int>(edges_.size()), threads_, [&](int e) {
    const double stretch = (x.row(edges_[e].a) - x.row(edges_[e].b)).norm() - edges_[e].rest;
    return 0.5 * pd.k_edge * stretch * stretch;
  });
  const double bending = orderedSum(static_cast<int>(bends_.size()), threads_, [&](int b) {
    const Bend& bend = bends_[b];
    Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) curvature += bend.K[j] * x.row(bend.v[j]).transpose();
    const double off = curvature.norm() - bend.rest_curvature;
    return 0.5 * pd.k_bend[b] * off * off;
  });
  return vertices + springs + bending;
}

void ClothSolver::selectContactPlanes(double u) {
  // Contact planes where each vertex starts the substep or where inertia takes it (the nearer, or the start's if it
  // is inside a part), linearised once, as the penalty's set is. Each body part is a surface of its own. Cloth
  // between two is held where it is with hold_pinched (moved with the parts; the torn edges near closing arms went
  // from 1,132 % to 192 %), never on their mid-surface as XPBD holds it (a shirt tore, 48 % mean strain over 60
  // frames); against both surfaces at once it was squeezed out faster (README).
  Implicit& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double reach = material_.thickness_m + kContactReachM;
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
    // A vertex that starts inside a part leaves it by its start's nearest surface: past the part's axis the
    // prediction's is the far one. A vertex released 27 mm inside a forearm, carried on by the velocity of its held
    // move, left by the far side and tore its edges to 750 % (CMU 01_01, long sleeves, frame 141).
    if (nearestSurface(i, X_.row(i).transpose(), u, d2, n2, m2, o2) && (d2 < d || d2 < 0.0)) {
      d = d2, n = n2, m = m2, o = o2;
    }
    pd.active[i] = d < reach;
    if (pd.active[i]) {
      pd.plane_normal.row(i) = n.transpose();
      pd.plane_motion.row(i) = m.transpose();
      pd.plane_offset[i] = o;
    }
  }
}

void ClothSolver::solveVbd(double h, double u) {
  Implicit& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double thickness = material_.thickness_m;
  const double mu = material_.friction;
  const double static_slip = kFrictionStaticSpeed * h;
  selectContactPlanes(u);
  pd.y = P_;
  const MatrixX3dR& y = pd.y;
  pd.x_prev = P_;
  double omega = 1.0;
  const double rho = config_.chebyshev_rho;
  // The energy's gradient and (positive) Hessian at vertex i, the other vertices held: inertia, incident springs
  // and bending.
  const auto elasticTerms = [&](int i, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const Eigen::Vector3d x = P_.row(i).transpose();
    g = mass_[i] * inv_h2 * (x - y.row(i).transpose());
    H = (mass_[i] * inv_h2 + pd.bend_hessian[i]) * Eigen::Matrix3d::Identity();  // bending: Gauss-Newton, k K^2 I
    for (int e = pd.edge_begin[i]; e < pd.edge_begin[i + 1]; ++e) {
      const auto& spring = pd.vertex_springs[e];
      const Eigen::Vector3d d = x - P_.row(spring.other).transpose();
      if (d.squaredNorm() < 1e-24) continue;
      Eigen::Vector3d ge;
      Eigen::Matrix3d He;
      springTerms(d, spring.rest, pd.k_edge, ge, He);
      g += ge;
      H += He;
    }
    for (int b = pd.bend_begin[i]; b < pd.bend_begin[i + 1]; ++b) {
      const auto& bend = pd.vertex_bends[b];
      const Eigen::Vector3d curvature = pd.bend_curvature.row(bend.bend).transpose();
      const double len = curvature.norm();
      const double keep = len > 1e-12 ? bend.rest_curvature / len : 0.0;
      g += (bend.w * (1.0 - keep)) * curvature;
    }
  };
  // Each bend's curvature sum_j K_j x_j, from the positions (the sweeps then keep it current as vertices move).
  const auto computeCurvatures = [&]() {
    const int num_bends = static_cast<int>(bends_.size());
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (int b = 0; b < num_bends; ++b) {
      const Bend& bend = bends_[b];
      Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) curvature += bend.K[j] * P_.row(bend.v[j]).transpose();
      pd.bend_curvature.row(b) = curvature.transpose();
    }
  };
  // Vertex i's depth past its contact plane (by the thickness; > 0 = penetrating, the penalty acting).
  const auto depthOf = [&](int i) {
    return thickness - (pd.plane_normal.row(i).dot(P_.row(i)) - pd.plane_offset[i]);
  };
  // Friction against the plane's motion, with the normal force lagged from the last substep (IPC, Li et al. 2020):
  // mu lambda f0(|slip|), a fixed potential over the substep, in both pieces. With the current penetration's force
  // instead, friction switched with the piece and the sweeps settled on a different path (37 mm from Newton's
  // solution of the same substeps on the walk, against 25 before the pieces were solved exactly).
  const auto frictionTerms = [&](int i, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const double force = mu * pd.normal_force[i];
    if (force <= 0.0) return;
    const Eigen::Vector3d n = pd.plane_normal.row(i).transpose();
    Eigen::Vector3d slip = (P_.row(i) - X_.row(i) - pd.plane_motion.row(i)).transpose();
    slip -= slip.dot(n) * n;
    const double w = force * frictionWeight(slip.norm(), static_slip);
    g += w * slip;
    H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
  };
  // The contact plane's penalty k/2 depth^2, added as the quadratic of the in-contact piece, extended to where
  // vertex i is (depth may be negative: the piece's gradient then points into the plane).
  const auto contactTerms = [&](int i, double depth, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const Eigen::Vector3d n = pd.plane_normal.row(i).transpose();
    const double k = pd.k_contact[i];
    g -= k * depth * n;
    H += k * n * n.transpose();
  };
  // Minus the energy's gradient summed per aggregate after the sweeps (the coarse level's right-hand side): each
  // listed spring's and bend's force once, inertia, friction and contact per vertex, then gathered in a fixed order.
  // Springs and bends inside an aggregate add nothing to its sum and are left out (on the 10k shirt 63 % of the
  // springs and 37 % of the bends).
  const auto movable = [&](int v) { return pd.row_of[v] >= 0 && !pd.held[v]; };
  const auto computeCoarseForce = [&]() {
    const int num_edges = static_cast<int>(pd.coarse_edges.size());
    const int num_bends = static_cast<int>(pd.coarse_bends.size());
#pragma omp parallel num_threads(threads_)
    {
#pragma omp for schedule(static) nowait
      for (int k = 0; k < num_edges; ++k) {
        const Edge& edge = edges_[pd.coarse_edges[k]];
        const Eigen::Vector3d d = (P_.row(edge.a) - P_.row(edge.b)).transpose();
        const double len = d.norm();
        const double scale = len < 1e-12 ? 0.0 : pd.k_edge * (len - edge.rest) / len;
        pd.edge_force.row(k) = (scale * d).transpose();
      }
#pragma omp for schedule(static) nowait
      for (int k = 0; k < num_bends; ++k) {
        const int b = pd.coarse_bends[k];
        const Eigen::Vector3d curvature = pd.bend_curvature.row(b).transpose();
        const double len = curvature.norm();
        const double keep = len > 1e-12 ? bends_[b].rest_curvature / len : 0.0;
        pd.bend_force.row(k) = (pd.k_bend[b] * (1.0 - keep) * curvature).transpose();
      }
#pragma omp for schedule(static)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (pd.held[i]) {
          pd.gradient.row(i).setZero();
          continue;
        }
        Eigen::Vector3d g = mass_[i] * inv_h2 * (P_.row(i) - y.row(i)).transpose();
        if (pd.active[i]) {
          Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // (the contact terms' Hessian, unused)
          frictionTerms(i, g, H);
          const double depth = depthOf(i);
          if (depth > 0.0) contactTerms(i, depth, g, H);
        }
        pd.gradient.row(i) = g.transpose();
      }
    }
    pd.coarse_rhs.setZero();
    const auto add = [&](int v, const Eigen::Vector3d& f) {
      if (movable(v)) pd.coarse_rhs.segment<3>(3 * pd.aggregate_of[v]) += f;
    };
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      pd.coarse_rhs.segment<3>(3 * pd.aggregate_of[i]) -= pd.gradient.row(i).transpose();
    }
    for (int k = 0; k < num_edges; ++k) {
      const Edge& edge = edges_[pd.coarse_edges[k]];
      add(edge.a, -pd.edge_force.row(k).transpose());
      add(edge.b, pd.edge_force.row(k).transpose());
    }
    for (int k = 0; k < num_bends; ++k) {
      const Bend& bend = bends_[pd.coarse_bends[k]];
      for (int j = 0; j < 4; ++j) add(bend.v[j], -bend.K[j] * pd.bend_force.row(k).transpose());
    }
  };
  // Vertex i's Newton step on its local model, whose contact penalty is piecewise quadratic along the plane's normal:
  // the step of the free piece if it stays out of contact, else the in-contact piece's (the model is convex, so
  // exactly one is consistent). Linearising on the side the vertex is on instead cycled with period two across the
  // plane, every other sweep in contact (the residual stayed at 2.5 mm from 20 to 60 iterations).
  const auto vertexStep = [&](int i) -> Eigen::Vector3d {
    Eigen::Vector3d g;
    Eigen::Matrix3d H;
    elasticTerms(i, g, H);
    if (!pd.active[i]) return -solveSpd3(H, g);
    frictionTerms(i, g, H);
    const Eigen::Vector3d free = -solveSpd3(H, g);
    const double depth = depthOf(i);
    if (depth - pd.plane_normal.row(i).dot(free) <= 0.0) return free;
    contactTerms(i, depth, g, H);
    return -solveSpd3(H, g);
  };
  // Vertex i's share of the energy with it moved by dx, the other vertices held: what its step must lower.
  const auto localEnergy = [&](int i, const Eigen::Vector3d& dx) {
    const Eigen::Vector3d x = P_.row(i).transpose() + dx;
    double e = vertexEnergy(i, x, h);
    for (int k = pd.edge_begin[i]; k < pd.edge_begin[i + 1]; ++k) {
      const auto& spring = pd.vertex_springs[k];
      const double stretch = (x - P_.row(spring.other).transpose()).norm() - spring.rest;
      e += 0.5 * pd.k_edge * stretch * stretch;
    }
    for (int k = pd.bend_begin[i]; k < pd.bend_begin[i + 1]; ++k) {
      const auto& bend = pd.vertex_bends[k];
      const double off =
          (pd.bend_curvature.row(bend.bend).transpose() + bend.K * dx).norm() - bend.rest_curvature;
      e += 0.5 * pd.k_bend[bend.bend] * off * off;
    }
    return e;
  };
  // The coarse matrix: the Galerkin product P^T H P of the Hessian at the substep's first iterate, with P the
  // aggregates' piecewise-constant prolongation (an aggregate's block sums its vertices' blocks; a spring inside
  // one cancels). The Hessian's anisotropy is what lets the coarse step move the soft modes: an isotropic k I per
  // spring, as first built, resists an aggregate's sideways drift against its neighbours as much as a stretch.
  const bool coarse = config_.coarse_correction && pd.aggregates > 0;
  if (coarse) {
    // This substep's listed springs and bends: the fixed ones and those inside an aggregate with a held vertex
    // (its share is left out of the sum, and its step is zero, so neither cancels).
    pd.coarse_edges = pd.coarse_edges_fixed;
    pd.coarse_bends = pd.coarse_bends_fixed;
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      if (!pd.held[i]) continue;
      for (int e = pd.edge_begin[i]; e < pd.edge_begin[i + 1]; ++e) {
        const int edge = pd.edge_inc[e].first;
        if (pd.edge_inside[edge] && !pd.edge_listed[edge]) pd.edge_listed[edge] = 1, pd.coarse_edges.push_back(edge);
      }
      for (int b = pd.bend_begin[i]; b < pd.bend_begin[i + 1]; ++b) {
        const int bend = pd.vertex_bends[b].bend;
        if (pd.bend_inside[bend] && !pd.bend_listed[bend]) pd.bend_listed[bend] = 1, pd.coarse_bends.push_back(bend);
      }
    }
    for (size_t k = pd.coarse_edges_fixed.size(); k < pd.coarse_edges.size(); ++k) {
      pd.edge_listed[pd.coarse_edges[k]] = 0;
    }
    for (size_t k = pd.coarse_bends_fixed.size(); k < pd.coarse_bends.size(); ++k) {
      pd.bend_listed[pd.coarse_bends[k]] = 0;
    }
    pd.coarse.setZero();
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      Eigen::Matrix3d H = mass_[i] * inv_h2 * Eigen::Matrix3d::Identity();
      if (!pd.held[i] && pd.active[i]) {
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        frictionTerms(i, g, H);
        // The penalty's Hessian where it acts, as in s^T H s below: with it for every vertex near a surface the
        // matrix was stiffer than the Hessian normal to the body, the best step along the coarse one 1.1-1.75x
        // the step taken (a probe on the walk), and tripling the sweeps moved the shirt 3.3 mm instead of 2.4.
        if (depthOf(i) > 0.0) contactTerms(i, 0.0, g, H);
      }
      pd.coarse.add(pd.coarse_vertex_block[r], H);
    }
    for (const int e : pd.coarse_edges) {  // (those inside an aggregate add zero to its block)
      const Edge& edge = edges_[e];
      const bool a = movable(edge.a), b = movable(edge.b);
      if (!a && !b) continue;
      const Eigen::Vector3d d = (P_.row(edge.a) - P_.row(edge.b)).transpose();
      if (d.squaredNorm() < 1e-24) continue;
      Eigen::Vector3d ge;
      Eigen::Matrix3d He;
      springTerms(d, edge.rest, pd.k_edge, ge, He);
      const double transverse = std::max(0.0, 1.0 - edge.rest / std::sqrt(d.squaredNorm()));
      if (transverse < kCoarseTransverseStrain) {
        const Eigen::Vector3d along = d.normalized();
        He += pd.k_edge * (kCoarseTransverseStrain - transverse) *
              (Eigen::Matrix3d::Identity() - along * along.transpose());
      }
      if (a) pd.coarse.add(pd.coarse_vertex_block[pd.row_of[edge.a]], He);
      if (b) pd.coarse.add(pd.coarse_vertex_block[pd.row_of[edge.b]], He);
      if (a && b) pd.coarse.add(pd.coarse_edge_blocks[e][0], -He), pd.coarse.add(pd.coarse_edge_blocks[e][1], -He);
    }
    for (const int bi : pd.coarse_bends) {
      const Bend& bend = bends_[bi];
      for (int i = 0; i < 4; ++i) {
        if (!movable(bend.v[i])) continue;
        for (int j = 0; j < 4; ++j) {
          if (!movable(bend.v[j])) continue;
          pd.coarse.add(pd.coarse_bend_blocks[bi][4 * i + j],
                        pd.k_bend[bi] * bend.K[i] * bend.K[j] * Eigen::Matrix3d::Identity());
        }
      }
    }
    pd.coarse_ldlt.factorize(pd.coarse.matrix);
    if (pd.coarse_ldlt.info() != Eigen::Success) throw InputError("vbd: the coarse matrix is not positive definite");
    pd.coarse_inv_d = pd.coarse_ldlt.vectorD().cwiseInverse();
  }
  // s^T H s of the coarse step s (prolonged: each vertex moves by its aggregate's) with the Hessian at the iterate.
  const auto coarseCurvature = [&]() {
    const int n = static_cast<int>(X_.rows());
#pragma omp parallel for schedule(static) num_threads(threads_)
    for (int v = 0; v < n; ++v) {
      if (pd.row_of[v] >= 0 && !pd.held[v]) {
        pd.prolonged_step.row(v) = pd.coarse_step.segment<3>(3 * pd.aggregate_of[v]).transpose();
      } else {
        pd.prolonged_step.row(v).setZero();
      }
    }
    const auto stepOf = [&](int v) -> Eigen::Vector3d { return pd.prolonged_step.row(v).transpose(); };
    const double vertices = orderedSum(rows, threads_, [&](int r) {
      const int i = pd.vertex_of[r];
      if (pd.held[i]) return 0.0;
      const Eigen::Vector3d si = stepOf(i);
      Eigen::Matrix3d H = mass_[i] * inv_h2 * Eigen::Matrix3d::Identity();
      if (pd.active[i]) {
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        frictionTerms(i, g, H);
        if (depthOf(i) > 0.0) contactTerms(i, 0.0, g, H);
      }
      return si.dot(H * si);
    });
    const double springs = orderedSum(static_cast<int>(pd.coarse_edges.size()), threads_, [&](int k) {
      const Edge& edge = edges_[pd.coarse_edges[k]];
      const Eigen::Vector3d ds = stepOf(edge.a) - stepOf(edge.b);
      if (ds.isZero()) return 0.0;
      const Eigen::Vector3d d = (P_.row(edge.a) - P_.row(edge.b)).transpose();
      const double len = d.norm();
      if (len < 1e-12) return 0.0;
      const double along = d.dot(ds) / len;
      // ds^T k (dd^T + max(0, 1 - l0/l)(I - dd^T)) ds
      return pd.k_edge * (along * along + std::max(0.0, 1.0 - edge.rest / len) * (ds.squaredNorm() - along * along));
    });
    const double bending = orderedSum(static_cast<int>(pd.coarse_bends.size()), threads_, [&](int k) {
      const int bi = pd.coarse_bends[k];
      const Bend& bend = bends_[bi];
      Eigen::Vector3d dc = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) dc += bend.K[j] * stepOf(bend.v[j]);
      return pd.k_bend[bi] * dc.squaredNorm();
    });
    return vertices + springs + bending;
  };
  // Anderson acceleration (Walker and Ni 2011) of the iteration x -> G(x) (a sweep and the coarse correction):
  // from the last m pairs of changes of residual r = G(x) - x and of G(x), the next iterate is
  // G(x_k) - dG theta with theta minimising |r_k - dR theta|; kept if the energy is below the last kept
  // iterate's, else G(x_k) (Peng et al. 2018; a plain iteration never raised it in 1,200 on the walk).
  const int window = config_.anderson_window;
  const int dofs = 3 * static_cast<int>(X_.rows());
  Eigen::Map<Eigen::VectorXd> x(P_.data(), dofs);
  const Eigen::Map<const Eigen::VectorXd> x_start(pd.x_iter.data(), dofs);
  int history = 0, slot = 0;
  bool extrapolated = false;
  double kept_energy = 0.0;
  const auto extrapolate = [&]() {
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAndersonWindow, kMaxAndersonWindow>;
    using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAndersonWindow, 1>;
    Small normal(history, history);
    SmallVector rhs(history);
    for (int a = 0; a < history; ++a) {
      rhs[a] = pd.anderson_dr.col(a).dot(pd.anderson_r);
      for (int b = 0; b <= a; ++b) normal(a, b) = normal(b, a) = pd.anderson_dr.col(a).dot(pd.anderson_dr.col(b));
    }
    // (A relative ridge: the columns become nearly dependent as the iteration converges.)
    normal.diagonal().array() += 1e-12 * normal.diagonal().sum() + std::numeric_limits<double>::min();
    const SmallVector theta = normal.ldlt().solve(rhs);
    if (!theta.allFinite()) return false;
    x.noalias() -= pd.anderson_dg.leftCols(history) * theta;
    return true;
  };
  const int colours = static_cast<int>(pd.colour_begin.size()) - 1;
  for (int it = 0; it < config_.stretch_iterations; ++it) {
    if (window > 0) {
      double e = implicitEnergy(P_, h);
      if (extrapolated && e > kept_energy) {
        x = pd.anderson_plain;
        history = 0;
        e = implicitEnergy(P_, h);
      }
      kept_energy = e;
    }
    pd.x_iter = P_;
    computeCurvatures();  // the coarse step and the extrapolation moved every vertex
    for (int c = 0; c < colours; ++c) {
#pragma omp parallel for schedule(static) num_threads(threads_)
      for (int k = pd.colour_begin[c]; k < pd.colour_begin[c + 1]; ++k) {
        const int i = pd.colour_vertex[k];
        if (pd.held[i]) continue;
        Eigen::Vector3d dx = vertexStep(i);
        if (!dx.allFinite()) continue;
        if (dx.squaredNorm() > pd.step_check_m2[i]) {
          // A long step may overshoot a model that is no longer valid there (compressed springs have no transverse
          // stiffness in it): kept only where it lowers the vertex's energy, halved until it does.
          const double before = localEnergy(i, Eigen::Vector3d::Zero());
          int halvings = 0;
          while (localEnergy(i, dx) > before && halvings < kStepHalvings) dx *= 0.5, ++halvings;
          if (halvings == kStepHalvings && localEnergy(i, dx) > before) continue;
        }
        P_.row(i) += dx.transpose();
        // No two vertices of a colour share a bend, so its curvature is updated by one thread at a time.
        for (int b = pd.bend_begin[i]; b < pd.bend_begin[i + 1]; ++b) {
          pd.bend_curvature.row(pd.vertex_bends[b].bend) += pd.vertex_bends[b].K * dx.transpose();
        }
      }
    }
    if (coarse) {
      // Coarse correction: the fine gradient summed per aggregate, one solve with the Galerkin matrix, the step
      // added to every vertex of the aggregate (the next sweep smooths it). It carries support across the cloth,
      // which a sweep moves a few rings.
      computeCoarseForce();
      pd.coarse_force = pd.coarse_rhs;
      // The factor's steps in place (SimplicialLDLT::solve allocates a temporary).
      pd.coarse_step = pd.coarse_ldlt.permutationP() * pd.coarse_rhs;
      pd.coarse_ldlt.matrixL().solveInPlace(pd.coarse_step);
      pd.coarse_step.array() *= pd.coarse_inv_d.array();
      pd.coarse_ldlt.matrixU().solveInPlace(pd.coarse_step);
      pd.coarse_rhs = pd.coarse_ldlt.permutationPinv() * pd.coarse_step;
      pd.coarse_step.swap(pd.coarse_rhs);
      // Its length: the minimiser along it of the quadratic model at the current iterate, at most the full step.
      // The matrix is the first iterate's; as the iterate moves away, the full step overshot (the shirt blew up
      // after 20 frames at 60 sweeps per substep).
      const double descent = pd.coarse_force.dot(pd.coarse_step), curvature = coarseCurvature();
      const double alpha = descent > 0.0 && curvature > 0.0 ? std::min(1.0, descent / curvature) : 0.0;
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (!pd.held[i]) P_.row(i) += alpha * pd.coarse_step.segment<3>(3 * pd.aggregate_of[i]).transpose();
      }
    }
    if (window > 0) {
      pd.anderson_plain = x;
      pd.anderson_r = x - x_start;
      if (it > 0) {
        pd.anderson_dr.col(slot) = pd.anderson_r - pd.anderson_r_prev;
        pd.anderson_dg.col(slot) = x - pd.anderson_g_prev;
        slot = (slot + 1) % window;
        history = std::min(history + 1, window);
      }
      pd.anderson_r_prev = pd.anderson_r;
      pd.anderson_g_prev = x;
      extrapolated = history > 0 && extrapolate();
    }
    // Chebyshev: x_{k+1} = omega (x^_{k+1} - x_{k-1}) + x_{k-1}; not over the coarse correction, with which it
    // diverged on stiff cloth (a 1e7 N/m sheet thrown 10 cm up off a ball; fine with rho = 0). Over the Galerkin
    // coarse step it still did (the sheet torn 115 %), though on cotton it made 10 sweeps as good as 20.
    if (rho > 0 && !coarse && window == 0 && it >= kChebyshevDelay) {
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
  if (extrapolated && implicitEnergy(P_, h) > kept_energy) x = pd.anderson_plain;
  recordNormalForces();
  if (!tracking_.empty()) solveTracking(u);
  pushOutLateContacts(h, u);
}

void ClothSolver::recordNormalForces() {
  Implicit& pd = *pd_;
  const double thickness = material_.thickness_m;
  for (const int i : pd.vertex_of) {
    const double depth = thickness - (pd.plane_normal.row(i).dot(P_.row(i)) - pd.plane_offset[i]);
    pd.normal_force[i] = pd.active[i] && depth > 0.0 ? pd.k_contact[i] * depth : 0.0;
  }
}

}  // namespace gp
