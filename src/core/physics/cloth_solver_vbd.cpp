// ClothSolver's Vertex Block Descent method (the contract: cloth_solver.h).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include "cloth_solver_projective.h"
#include "solver/cloth_state.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

void ImplicitMethods::buildVbd(const ClothState& state) {
  // Greedy colouring in vertex order of the graph whose edges join vertices sharing an edge or a bending stencil:
  // a colour's vertices read only other colours' positions, so they update in parallel, in any order, exactly.
  ImplicitState& pd = *pd_;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int n = static_cast<int>(state.X.rows());
  std::vector<std::set<int>> neighbours(n);
  for (const ClothEdge& e : edges) {
    neighbours[e.a].insert(e.b);
    neighbours[e.b].insert(e.a);
  }
  for (const ClothBend& b : bends) {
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
    if (inv_mass[v] != 0.0) ++pd.colour_begin[colour[v] + 1];
  }
  for (int c = 0; c < colours; ++c) pd.colour_begin[c + 1] += pd.colour_begin[c];
  pd.colour_vertex.resize(pd.colour_begin[colours]);
  std::vector<int> fill(pd.colour_begin.begin(), pd.colour_begin.end() - 1);
  for (int v = 0; v < n; ++v) {
    if (inv_mass[v] != 0.0) pd.colour_vertex[fill[colour[v]]++] = v;
  }
  // Aggregates for the coarse level: seeds in vertex order, each taking the unassigned free vertices within two
  // rings of it (about 19 vertices on a regular mesh: ~530 aggregates on the 10k shirt).
  pd.aggregate_of.assign(n, -1);
  pd.aggregates = 0;
  std::vector<std::vector<int>> ring(n);
  for (const ClothEdge& e : edges) {
    ring[e.a].push_back(e.b);
    ring[e.b].push_back(e.a);
  }
  for (int v = 0; v < n; ++v) {
    if (inv_mass[v] == 0.0 || pd.aggregate_of[v] >= 0) continue;
    const int a = pd.aggregates++;
    pd.aggregate_of[v] = a;
    std::vector<int> frontier = {v};
    for (int depth = 0; depth < 2; ++depth) {
      std::vector<int> next;
      for (const int u : frontier) {
        for (const int w : ring[u]) {
          if (inv_mass[w] != 0.0 && pd.aggregate_of[w] < 0) pd.aggregate_of[w] = a, next.push_back(w);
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
  pd.coarse_edge_blocks.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = aggregateRow(edges[e].a), b = aggregateRow(edges[e].b);
    pd.coarse_edge_blocks[e] = {pd.coarse.block(a, b), pd.coarse.block(b, a)};
  }
  pd.coarse_bend_blocks.resize(bends.size());
  for (size_t b = 0; b < bends.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        pd.coarse_bend_blocks[b][4 * i + j] = pd.coarse.block(aggregateRow(bends[b].v[i]), aggregateRow(bends[b].v[j]));
      }
    }
  }
  pd.edge_inside.assign(edges.size(), 0);
  pd.coarse_edges_fixed.clear();
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = aggregateRow(edges[e].a);
    pd.edge_inside[e] = a >= 0 && a == aggregateRow(edges[e].b);
    if (!pd.edge_inside[e]) pd.coarse_edges_fixed.push_back(static_cast<int>(e));
  }
  pd.bend_inside.assign(bends.size(), 0);
  pd.coarse_bends_fixed.clear();
  for (size_t b = 0; b < bends.size(); ++b) {
    const ClothBend& bend = bends[b];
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
  pd.edge_listed.assign(edges.size(), 0);
  pd.bend_listed.assign(bends.size(), 0);
  pd.coarse_edges.reserve(edges.size());  // (the held vertices' are added per substep, without allocating)
  pd.coarse_bends.reserve(bends.size());
  pd.coarse.finish(pd.aggregates);
  pd.coarse_ldlt.analyzePattern(pd.coarse.matrix);
  pd.vertex_springs.resize(pd.edge_inc.size());
  for (size_t k = 0; k < pd.edge_inc.size(); ++k) {
    const auto [e, sign] = pd.edge_inc[k];
    pd.vertex_springs[k] = {sign > 0 ? edges[e].b : edges[e].a, edges[e].rest};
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
      const double K = bends[bi].K[slot];
      pd.vertex_bends[k] = {bi, K, pd.k_bend[bi] * K, bends[bi].rest_curvature};
      pd.bend_hessian[v] += pd.k_bend[bi] * K * K;
    }
  }
  pd.gradient.setZero(n, 3);
  pd.edge_force.setZero(edges.size(), 3);
  pd.bend_force.setZero(bends.size(), 3);
  pd.bend_curvature.setZero(bends.size(), 3);
  pd.prolonged_step.setZero(n, 3);
  pd.coarse_rhs.setZero(3 * pd.aggregates);
  pd.coarse_step.setZero(3 * pd.aggregates);
  pd.coarse_force.setZero(3 * pd.aggregates);
  pd.x_iter.setZero(n, 3);
  pd.x_prev.setZero(n, 3);
  const int window = state.config.anderson_window;
  pd.anderson_dr.setZero(window > 0 ? 3 * n : 0, window);
  pd.anderson_dg.setZero(window > 0 ? 3 * n : 0, window);
  for (Eigen::VectorXd* v : {&pd.anderson_r, &pd.anderson_r_prev, &pd.anderson_g_prev, &pd.anderson_plain}) {
    v->setZero(window > 0 ? 3 * n : 0);
  }
}

void ImplicitMethods::solveVbd(ClothState& state, double h, double u) {
  ImplicitState& pd = *pd_;
  MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const Eigen::VectorXd& mass = state.mass;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double thickness = state.material.thickness_m;
  const double mu = state.material.friction;
  const double static_slip = kFrictionStaticSpeed * h;
  selectContactPlanes(state, pd.vertex_of, state.config.hold_pinched, u, pd.contact);
  pd.y = P;
  const MatrixX3dR& y = pd.y;
  pd.x_prev = P;
  double omega = 1.0;
  const double rho = state.config.chebyshev_rho;
  // The energy's gradient and (positive) Hessian at vertex i, the other vertices held: inertia, incident springs
  // and bending.
  const auto elasticTerms = [&](int i, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const Eigen::Vector3d x = P.row(i).transpose();
    g = mass[i] * inv_h2 * (x - y.row(i).transpose());
    H = (mass[i] * inv_h2 + pd.bend_hessian[i]) * Eigen::Matrix3d::Identity();  // bending: Gauss-Newton, k K^2 I
    for (int e = pd.edge_begin[i]; e < pd.edge_begin[i + 1]; ++e) {
      const auto& spring = pd.vertex_springs[e];
      const Eigen::Vector3d d = x - P.row(spring.other).transpose();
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
    const int num_bends = static_cast<int>(bends.size());
#pragma omp parallel for schedule(static) num_threads(state.threads)
    for (int b = 0; b < num_bends; ++b) {
      const ClothBend& bend = bends[b];
      Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) curvature += bend.K[j] * P.row(bend.v[j]).transpose();
      pd.bend_curvature.row(b) = curvature.transpose();
    }
  };
  // Vertex i's depth past its contact plane (by the thickness; > 0 = penetrating, the penalty acting).
  const auto depthOf = [&](int i) {
    return thickness - (pd.contact.normal.row(i).dot(P.row(i)) - pd.contact.offset[i]);
  };
  // Friction against the plane's motion, with the normal force lagged from the last substep (IPC, Li et al. 2020):
  // mu lambda f0(|slip|), a fixed potential over the substep, in both pieces. With the current penetration's force
  // instead, friction switched with the piece and the sweeps settled on a different path (37 mm from Newton's
  // solution of the same substeps on the walk, against 25 before the pieces were solved exactly).
  const auto frictionTerms = [&](int i, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const double force = mu * pd.contact.normal_force[i];
    if (force <= 0.0) return;
    const Eigen::Vector3d n = pd.contact.normal.row(i).transpose();
    Eigen::Vector3d slip = (P.row(i) - X.row(i) - pd.contact.motion.row(i)).transpose();
    slip -= slip.dot(n) * n;
    const double w = force * frictionWeight(slip.norm(), static_slip);
    g += w * slip;
    H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
  };
  // The contact plane's penalty k/2 depth^2, added as the quadratic of the in-contact piece, extended to where
  // vertex i is (depth may be negative: the piece's gradient then points into the plane).
  const auto contactTerms = [&](int i, double depth, Eigen::Vector3d& g, Eigen::Matrix3d& H) {
    const Eigen::Vector3d n = pd.contact.normal.row(i).transpose();
    const double k = pd.contact.stiffness[i];
    g -= k * depth * n;
    H += k * n * n.transpose();
  };
  // Minus the energy's gradient summed per aggregate after the sweeps (the coarse level's right-hand side): each
  // listed spring's and bend's force once, inertia, friction and contact per vertex, then gathered in a fixed order.
  // Springs and bends inside an aggregate add nothing to its sum and are left out (on the 10k shirt 63 % of the
  // springs and 37 % of the bends).
  const auto movable = [&](int v) { return pd.row_of[v] >= 0 && !pd.contact.held[v]; };
  const auto computeCoarseForce = [&]() {
    const int num_edges = static_cast<int>(pd.coarse_edges.size());
    const int num_bends = static_cast<int>(pd.coarse_bends.size());
#pragma omp parallel num_threads(state.threads)
    {
#pragma omp for schedule(static) nowait
      for (int k = 0; k < num_edges; ++k) {
        const ClothEdge& edge = edges[pd.coarse_edges[k]];
        const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
        const double len = d.norm();
        const double scale = len < 1e-12 ? 0.0 : pd.k_edge * (len - edge.rest) / len;
        pd.edge_force.row(k) = (scale * d).transpose();
      }
#pragma omp for schedule(static) nowait
      for (int k = 0; k < num_bends; ++k) {
        const int b = pd.coarse_bends[k];
        const Eigen::Vector3d curvature = pd.bend_curvature.row(b).transpose();
        const double len = curvature.norm();
        const double keep = len > 1e-12 ? bends[b].rest_curvature / len : 0.0;
        pd.bend_force.row(k) = (pd.k_bend[b] * (1.0 - keep) * curvature).transpose();
      }
#pragma omp for schedule(static)
      for (int r = 0; r < rows; ++r) {
        const int i = pd.vertex_of[r];
        if (pd.contact.held[i]) {
          pd.gradient.row(i).setZero();
          continue;
        }
        Eigen::Vector3d g = mass[i] * inv_h2 * (P.row(i) - y.row(i)).transpose();
        if (pd.contact.active[i]) {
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
      const ClothEdge& edge = edges[pd.coarse_edges[k]];
      add(edge.a, -pd.edge_force.row(k).transpose());
      add(edge.b, pd.edge_force.row(k).transpose());
    }
    for (int k = 0; k < num_bends; ++k) {
      const ClothBend& bend = bends[pd.coarse_bends[k]];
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
    if (!pd.contact.active[i]) return -solveSpd3(H, g);
    frictionTerms(i, g, H);
    const Eigen::Vector3d free = -solveSpd3(H, g);
    const double depth = depthOf(i);
    if (depth - pd.contact.normal.row(i).dot(free) <= 0.0) return free;
    contactTerms(i, depth, g, H);
    return -solveSpd3(H, g);
  };
  // Vertex i's share of the energy with it moved by dx, the other vertices held: what its step must lower.
  const auto localEnergy = [&](int i, const Eigen::Vector3d& dx) {
    const Eigen::Vector3d x = P.row(i).transpose() + dx;
    double e = vertexEnergy(state, pd, pd.contact, i, x, h);
    for (int k = pd.edge_begin[i]; k < pd.edge_begin[i + 1]; ++k) {
      const auto& spring = pd.vertex_springs[k];
      const double stretch = (x - P.row(spring.other).transpose()).norm() - spring.rest;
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
  const bool coarse = state.config.coarse_correction && pd.aggregates > 0;
  if (coarse) {
    // This substep's listed springs and bends: the fixed ones and those inside an aggregate with a held vertex
    // (its share is left out of the sum, and its step is zero, so neither cancels).
    pd.coarse_edges = pd.coarse_edges_fixed;
    pd.coarse_bends = pd.coarse_bends_fixed;
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      if (!pd.contact.held[i]) continue;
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
      Eigen::Matrix3d H = mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
      if (!pd.contact.held[i] && pd.contact.active[i]) {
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
      const ClothEdge& edge = edges[e];
      const bool a = movable(edge.a), b = movable(edge.b);
      if (!a && !b) continue;
      const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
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
      const ClothBend& bend = bends[bi];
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
    const int n = static_cast<int>(X.rows());
#pragma omp parallel for schedule(static) num_threads(state.threads)
    for (int v = 0; v < n; ++v) {
      if (pd.row_of[v] >= 0 && !pd.contact.held[v]) {
        pd.prolonged_step.row(v) = pd.coarse_step.segment<3>(3 * pd.aggregate_of[v]).transpose();
      } else {
        pd.prolonged_step.row(v).setZero();
      }
    }
    const auto stepOf = [&](int v) -> Eigen::Vector3d { return pd.prolonged_step.row(v).transpose(); };
    const double vertices = orderedSum(rows, state.threads, [&](int r) {
      const int i = pd.vertex_of[r];
      if (pd.contact.held[i]) return 0.0;
      const Eigen::Vector3d si = stepOf(i);
      Eigen::Matrix3d H = mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
      if (pd.contact.active[i]) {
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        frictionTerms(i, g, H);
        if (depthOf(i) > 0.0) contactTerms(i, 0.0, g, H);
      }
      return si.dot(H * si);
    });
    const double springs = orderedSum(static_cast<int>(pd.coarse_edges.size()), state.threads, [&](int k) {
      const ClothEdge& edge = edges[pd.coarse_edges[k]];
      const Eigen::Vector3d ds = stepOf(edge.a) - stepOf(edge.b);
      if (ds.isZero()) return 0.0;
      const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
      const double len = d.norm();
      if (len < 1e-12) return 0.0;
      const double along = d.dot(ds) / len;
      // ds^T k (dd^T + max(0, 1 - l0/l)(I - dd^T)) ds
      return pd.k_edge * (along * along + std::max(0.0, 1.0 - edge.rest / len) * (ds.squaredNorm() - along * along));
    });
    const double bending = orderedSum(static_cast<int>(pd.coarse_bends.size()), state.threads, [&](int k) {
      const int bi = pd.coarse_bends[k];
      const ClothBend& bend = bends[bi];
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
  const int window = state.config.anderson_window;
  const int dofs = 3 * static_cast<int>(X.rows());
  Eigen::Map<Eigen::VectorXd> x(P.data(), dofs);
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
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    if (window > 0) {
      double e = implicitEnergy(state, pd, pd.contact, P, h);
      if (extrapolated && e > kept_energy) {
        x = pd.anderson_plain;
        history = 0;
        e = implicitEnergy(state, pd, pd.contact, P, h);
      }
      kept_energy = e;
    }
    pd.x_iter = P;
    computeCurvatures();  // the coarse step and the extrapolation moved every vertex
    for (int c = 0; c < colours; ++c) {
#pragma omp parallel for schedule(static) num_threads(state.threads)
      for (int k = pd.colour_begin[c]; k < pd.colour_begin[c + 1]; ++k) {
        const int i = pd.colour_vertex[k];
        if (pd.contact.held[i]) continue;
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
        P.row(i) += dx.transpose();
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
        if (!pd.contact.held[i]) P.row(i) += alpha * pd.coarse_step.segment<3>(3 * pd.aggregate_of[i]).transpose();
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
#pragma omp parallel for schedule(static) num_threads(state.threads) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      if (pd.contact.held[i]) continue;
      const Eigen::RowVector3d next = omega * (P.row(i) - pd.x_prev.row(i)) + pd.x_prev.row(i);
      moved = std::max(moved, (next - pd.x_iter.row(i)).norm());
      pd.x_prev.row(i) = pd.x_iter.row(i);
      P.row(i) = next;
    }
    state.residual_m = moved;
  }
  if (extrapolated && implicitEnergy(state, pd, pd.contact, P, h) > kept_energy) x = pd.anderson_plain;
  recordNormalForces(state, pd.vertex_of, pd.contact);
  if (!state.tracking.empty()) solveTracking(state, u);
  pushOutLateContacts(state, pd.vertex_of, &pd.contact.held, pd.contact.active, h, u);
}

}  // namespace gp
