// VBD's coarse level (vbd_method.h): the vertices' aggregates and the coarse matrix's pattern, then after each
// sweep one translation per aggregate from the Galerkin product of the Hessian. Local sweeps move information a few
// rings per iteration; this carries support across the cloth.

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/util/error.h"
#include "vbd_method.h"

namespace gp {

namespace {

// springTerms out of line, as it was when VBD's substep was one function too large to inline it into: inlined
// here, the compiler contracts the products of the spring's Hessian with the transverse floor added to it
// (kCoarseTransverseStrain) into fused multiply-adds (-march=native), which moved the coarse matrix, and so every
// VBD run with the coarse correction, in the last bits from the sequences written before the split.
[[gnu::noinline]] void springBlock(const Eigen::Vector3d& d, double rest, double k, Eigen::Vector3d& g,
                                   Eigen::Matrix3d& H) {
  springTerms(d, rest, k, g, H);
}

}  // namespace

void VbdMethod::buildAggregates(const ClothState& state) {
  // Seeds in vertex order, each taking the unassigned free vertices within two rings of it (about 19 vertices on a
  // regular mesh: ~530 aggregates on the 10k shirt).
  const int n = static_cast<int>(state.X.rows());
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  aggregate_of_.assign(n, -1);
  aggregates_ = 0;
  std::vector<std::vector<int>> ring(n);
  for (const ClothEdge& e : state.edges) {
    ring[e.a].push_back(e.b);
    ring[e.b].push_back(e.a);
  }
  for (int v = 0; v < n; ++v) {
    if (inv_mass[v] == 0.0 || aggregate_of_[v] >= 0) continue;
    const int a = aggregates_++;
    aggregate_of_[v] = a;
    std::vector<int> frontier = {v};
    for (int depth = 0; depth < 2; ++depth) {
      std::vector<int> next;
      for (const int u : frontier) {
        for (const int w : ring[u]) {
          if (inv_mass[w] != 0.0 && aggregate_of_[w] < 0) aggregate_of_[w] = a, next.push_back(w);
        }
      }
      frontier.swap(next);
    }
  }
}

void VbdMethod::buildCoarsePattern(const ClothState& state) {
  // 3x3 blocks between aggregates joined by an edge or a bending stencil.
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const auto aggregateRow = [&](int v) { return system_.row_of[v] >= 0 ? aggregate_of_[v] : -1; };
  coarse_ = BlockMatrix();
  coarse_vertex_block_.resize(system_.vertex_of.size());
  for (size_t r = 0; r < system_.vertex_of.size(); ++r) {
    const int a = aggregate_of_[system_.vertex_of[r]];
    coarse_vertex_block_[r] = coarse_.block(a, a);
  }
  coarse_edge_blocks_.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = aggregateRow(edges[e].a), b = aggregateRow(edges[e].b);
    coarse_edge_blocks_[e] = {coarse_.block(a, b), coarse_.block(b, a)};
  }
  coarse_bend_blocks_.resize(bends.size());
  for (size_t b = 0; b < bends.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        coarse_bend_blocks_[b][4 * i + j] = coarse_.block(aggregateRow(bends[b].v[i]), aggregateRow(bends[b].v[j]));
      }
    }
  }
  edge_inside_.assign(edges.size(), 0);
  coarse_edges_fixed_.clear();
  for (size_t e = 0; e < edges.size(); ++e) {
    const int a = aggregateRow(edges[e].a);
    edge_inside_[e] = a >= 0 && a == aggregateRow(edges[e].b);
    if (!edge_inside_[e]) coarse_edges_fixed_.push_back(static_cast<int>(e));
  }
  bend_inside_.assign(bends.size(), 0);
  coarse_bends_fixed_.clear();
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
    bend_inside_[b] = inside && std::abs(sum) <= 1e-12 * size;
    if (!bend_inside_[b]) coarse_bends_fixed_.push_back(static_cast<int>(b));
  }
  edge_listed_.assign(edges.size(), 0);
  bend_listed_.assign(bends.size(), 0);
  coarse_edges_.reserve(edges.size());  // (the held vertices' are added per substep, without allocating)
  coarse_bends_.reserve(bends.size());
  coarse_.finish(aggregates_);
  coarse_ldlt_.analyzePattern(coarse_.matrix);
  const int n = static_cast<int>(state.X.rows());
  gradient_.setZero(n, 3);
  term_force_.setZero(edges.size() + bends.size(), 3);
  // Each aggregate's rows, in row order.
  aggregate_row_begin_.assign(aggregates_ + 1, 0);
  for (const int v : system_.vertex_of) ++aggregate_row_begin_[aggregate_of_[v] + 1];
  for (int a = 0; a < aggregates_; ++a) aggregate_row_begin_[a + 1] += aggregate_row_begin_[a];
  aggregate_rows_.resize(system_.vertex_of.size());
  gather_.reserve(2 * edges.size() + 4 * bends.size());  // (listGatherTerms fills it per substep, not allocating)
  gather_fill_.assign(aggregate_row_begin_.begin(), aggregate_row_begin_.end() - 1);  // (as scratch here)
  for (size_t r = 0; r < system_.vertex_of.size(); ++r) {
    aggregate_rows_[gather_fill_[aggregate_of_[system_.vertex_of[r]]]++] = static_cast<int>(r);
  }
  prolonged_step_.setZero(n, 3);
  coarse_rhs_.setZero(3 * aggregates_);
  coarse_step_.setZero(3 * aggregates_);
  coarse_force_.setZero(3 * aggregates_);
}

void VbdMethod::prepareCoarse(const ClothState& state, double h) {
  // The coarse matrix: the Galerkin product P^T H P of the Hessian at the substep's first iterate, with P the
  // aggregates' piecewise-constant prolongation (an aggregate's block sums its vertices' blocks; a spring inside
  // one cancels). The Hessian's anisotropy is what lets the coarse step move the soft modes: an isotropic k I per
  // spring, as first built, resists an aggregate's sideways drift against its neighbours as much as a stretch.
  const MatrixX3dR& P = state.P;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const auto movable = [&](int v) { return system_.row_of[v] >= 0 && !contact_.held[v]; };
  // This substep's listed springs and bends: the fixed ones and those inside an aggregate with a held vertex (its
  // share is left out of the sum, and its step is zero, so neither cancels).
  coarse_edges_ = coarse_edges_fixed_;
  coarse_bends_ = coarse_bends_fixed_;
  for (int r = 0; r < rows; ++r) {
    const int i = system_.vertex_of[r];
    if (!contact_.held[i]) continue;
    for (int e = system_.edge_begin[i]; e < system_.edge_begin[i + 1]; ++e) {
      const int edge = system_.edge_inc[e].first;
      if (edge_inside_[edge] && !edge_listed_[edge]) edge_listed_[edge] = 1, coarse_edges_.push_back(edge);
    }
    for (int b = system_.bend_begin[i]; b < system_.bend_begin[i + 1]; ++b) {
      const int bend = vertex_bends_[b].bend;
      if (bend_inside_[bend] && !bend_listed_[bend]) bend_listed_[bend] = 1, coarse_bends_.push_back(bend);
    }
  }
  for (size_t k = coarse_edges_fixed_.size(); k < coarse_edges_.size(); ++k) edge_listed_[coarse_edges_[k]] = 0;
  for (size_t k = coarse_bends_fixed_.size(); k < coarse_bends_.size(); ++k) bend_listed_[coarse_bends_[k]] = 0;
  listGatherTerms(state);
  coarse_.setZero();
  for (int r = 0; r < rows; ++r) {
    const int i = system_.vertex_of[r];
    Eigen::Matrix3d H = state.mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
    if (!contact_.held[i] && contact_.active[i]) {
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      frictionTerms(state, i, h, g, H);
      // The penalty's Hessian where it acts, as in s^T H s below: with it for every vertex near a surface the
      // matrix was stiffer than the Hessian normal to the body, the best step along the coarse one 1.1-1.75x
      // the step taken (a probe on the walk), and tripling the sweeps moved the shirt 3.3 mm instead of 2.4.
      if (depthOf(state, i) > 0.0) contactTerms(i, 0.0, g, H);
    }
    coarse_.add(coarse_vertex_block_[r], H);
  }
  for (const int e : coarse_edges_) {  // (those inside an aggregate add zero to its block)
    const ClothEdge& edge = edges[e];
    const bool a = movable(edge.a), b = movable(edge.b);
    if (!a && !b) continue;
    const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
    if (d.squaredNorm() < 1e-24) continue;
    Eigen::Vector3d ge;
    Eigen::Matrix3d He;
    springBlock(d, edge.rest, system_.k_edge, ge, He);
    const double transverse = std::max(0.0, 1.0 - edge.rest / std::sqrt(d.squaredNorm()));
    if (transverse < kCoarseTransverseStrain) {
      const Eigen::Vector3d along = d.normalized();
      He += system_.k_edge * (kCoarseTransverseStrain - transverse) *
            (Eigen::Matrix3d::Identity() - along * along.transpose());
    }
    if (a) coarse_.add(coarse_vertex_block_[system_.row_of[edge.a]], He);
    if (b) coarse_.add(coarse_vertex_block_[system_.row_of[edge.b]], He);
    if (a && b) coarse_.add(coarse_edge_blocks_[e][0], -He), coarse_.add(coarse_edge_blocks_[e][1], -He);
  }
  for (const int bi : coarse_bends_) {
    const ClothBend& bend = bends[bi];
    for (int i = 0; i < 4; ++i) {
      if (!movable(bend.v[i])) continue;
      for (int j = 0; j < 4; ++j) {
        if (!movable(bend.v[j])) continue;
        coarse_.addScaledIdentity(coarse_bend_blocks_[bi][4 * i + j], system_.k_bend[bi] * bend.K[i] * bend.K[j]);
      }
    }
  }
  coarse_ldlt_.factorize(coarse_.matrix);
  if (coarse_ldlt_.info() != Eigen::Success) throw InputError("vbd: the coarse matrix is not positive definite");
  coarse_inv_d_ = coarse_ldlt_.vectorD().cwiseInverse();
}

void VbdMethod::listGatherTerms(const ClothState& state) {
  // Each aggregate's terms in one fixed order (its springs, then its bends), whichever thread sums them: the same
  // bits on any number of threads.
  const auto movable = [&](int v) { return system_.row_of[v] >= 0 && !contact_.held[v]; };
  const int num_edges = static_cast<int>(coarse_edges_.size());
  const auto forEachTerm = [&](const auto& f) {
    for (int k = 0; k < num_edges; ++k) {
      const ClothEdge& edge = state.edges[coarse_edges_[k]];
      if (movable(edge.a)) f(edge.a, k, -1.0);
      if (movable(edge.b)) f(edge.b, k, 1.0);
    }
    for (int k = 0; k < static_cast<int>(coarse_bends_.size()); ++k) {
      const ClothBend& bend = state.bends[coarse_bends_[k]];
      for (int j = 0; j < 4; ++j) {
        if (movable(bend.v[j])) f(bend.v[j], num_edges + k, -bend.K[j]);
      }
    }
  };
  gather_begin_.assign(aggregates_ + 1, 0);
  forEachTerm([&](int v, int, double) { ++gather_begin_[aggregate_of_[v] + 1]; });
  for (int a = 0; a < aggregates_; ++a) gather_begin_[a + 1] += gather_begin_[a];
  gather_.resize(gather_begin_[aggregates_]);
  gather_fill_.assign(gather_begin_.begin(), gather_begin_.end() - 1);
  forEachTerm([&](int v, int row, double w) { gather_[gather_fill_[aggregate_of_[v]]++] = {row, w}; });
}

void VbdMethod::computeCoarseForce(const ClothState& state, double h) {
  // Each listed spring's and bend's force once, inertia, friction and contact per vertex, then gathered in a fixed
  // order. Springs and bends inside an aggregate add nothing to its sum and are left out (on the 10k shirt 63 % of
  // the springs and 37 % of the bends).
  const MatrixX3dR& P = state.P;
  const MatrixX3dR& y = system_.y;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const int num_edges = static_cast<int>(coarse_edges_.size());
  const int num_bends = static_cast<int>(coarse_bends_.size());
#pragma omp parallel num_threads(state.threads)
  {
#pragma omp for schedule(static) nowait
    for (int k = 0; k < num_edges; ++k) {
      const ClothEdge& edge = edges[coarse_edges_[k]];
      const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
      const double len = d.norm();
      const double scale = len < 1e-12 ? 0.0 : system_.k_edge * (len - edge.rest) / len;
      term_force_.row(k) = (scale * d).transpose();
    }
#pragma omp for schedule(static) nowait
    for (int k = 0; k < num_bends; ++k) {
      const int b = coarse_bends_[k];
      const Eigen::Vector3d curvature = bend_curvature_.row(b).transpose();
      const double len = curvature.norm();
      const double keep = len > 1e-12 ? bends[b].rest_curvature / len : 0.0;
      term_force_.row(num_edges + k) = (system_.k_bend[b] * (1.0 - keep) * curvature).transpose();
    }
#pragma omp for schedule(static)
    for (int r = 0; r < rows; ++r) {
      const int i = system_.vertex_of[r];
      if (contact_.held[i]) {
        gradient_.row(i).setZero();
        continue;
      }
      Eigen::Vector3d g = state.mass[i] * inv_h2 * (P.row(i) - y.row(i)).transpose();
      if (contact_.active[i]) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // (the contact terms' Hessian, unused)
        frictionTerms(state, i, h, g, H);
        const double depth = depthOf(state, i);
        if (depth > 0.0) contactTerms(i, depth, g, H);
      }
      if (self_on_) {
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // (unused)
        self_.addTerms(i, P.row(i).transpose(), nullptr, 0, [&](int v) { return P.row(v); }, g, H);
      }
      gradient_.row(i) = g.transpose();
    }
    // Per aggregate: minus its vertices' gradients, then its terms of the springs and bends (listGatherTerms).
#pragma omp for schedule(static)
    for (int a = 0; a < aggregates_; ++a) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int k = aggregate_row_begin_[a]; k < aggregate_row_begin_[a + 1]; ++k) {
        sum -= gradient_.row(system_.vertex_of[aggregate_rows_[k]]).transpose();
      }
      for (int k = gather_begin_[a]; k < gather_begin_[a + 1]; ++k) {
        sum += gather_[k].weight * term_force_.row(gather_[k].row).transpose();
      }
      coarse_rhs_.segment<3>(3 * a) = sum;
    }
  }
}

double VbdMethod::coarseCurvature(const ClothState& state, double h) {
  // Prolonged: each vertex moves by its aggregate's step.
  const MatrixX3dR& P = state.P;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const int n = static_cast<int>(state.X.rows());
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int v = 0; v < n; ++v) {
    if (system_.row_of[v] >= 0 && !contact_.held[v]) {
      prolonged_step_.row(v) = coarse_step_.segment<3>(3 * aggregate_of_[v]).transpose();
    } else {
      prolonged_step_.row(v).setZero();
    }
  }
  const auto stepOf = [&](int v) -> Eigen::Vector3d { return prolonged_step_.row(v).transpose(); };
  const double vertices = orderedSum(rows, state.threads, [&](int r) {
    const int i = system_.vertex_of[r];
    if (contact_.held[i]) return 0.0;
    const Eigen::Vector3d si = stepOf(i);
    Eigen::Matrix3d H = state.mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
    if (contact_.active[i]) {
      Eigen::Vector3d g = Eigen::Vector3d::Zero();
      frictionTerms(state, i, h, g, H);
      if (depthOf(state, i) > 0.0) contactTerms(i, 0.0, g, H);
    }
    return si.dot(H * si);
  });
  const double springs = orderedSum(static_cast<int>(coarse_edges_.size()), state.threads, [&](int k) {
    const ClothEdge& edge = edges[coarse_edges_[k]];
    const Eigen::Vector3d ds = stepOf(edge.a) - stepOf(edge.b);
    if (ds.isZero()) return 0.0;
    const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
    const double len = d.norm();
    if (len < 1e-12) return 0.0;
    const double along = d.dot(ds) / len;
    // ds^T k (dd^T + max(0, 1 - l0/l)(I - dd^T)) ds
    return system_.k_edge * (along * along + std::max(0.0, 1.0 - edge.rest / len) * (ds.squaredNorm() - along * along));
  });
  const double bending = orderedSum(static_cast<int>(coarse_bends_.size()), state.threads, [&](int k) {
    const int bi = coarse_bends_[k];
    const ClothBend& bend = bends[bi];
    Eigen::Vector3d dc = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) dc += bend.K[j] * stepOf(bend.v[j]);
    return system_.k_bend[bi] * dc.squaredNorm();
  });
  const double self = self_on_ ? self_.curvature(P, prolonged_step_) : 0.0;
  return vertices + springs + bending + self;
}

void VbdMethod::coarseCorrection(ClothState& state, double h) {
  // The fine gradient summed per aggregate, one solve with the Galerkin matrix, the step added to every vertex of
  // the aggregate (the next sweep smooths it).
  MatrixX3dR& P = state.P;
  const int rows = static_cast<int>(system_.vertex_of.size());
  computeCoarseForce(state, h);
  coarse_force_ = coarse_rhs_;
  // The factor's steps in place (SimplicialLDLT::solve allocates a temporary).
  coarse_step_ = coarse_ldlt_.permutationP() * coarse_rhs_;
  coarse_ldlt_.matrixL().solveInPlace(coarse_step_);
  coarse_step_.array() *= coarse_inv_d_.array();
  coarse_ldlt_.matrixU().solveInPlace(coarse_step_);
  coarse_rhs_ = coarse_ldlt_.permutationPinv() * coarse_step_;
  coarse_step_.swap(coarse_rhs_);
  // Its length: the minimiser along it of the quadratic model at the current iterate, at most the full step.
  // The matrix is the first iterate's; as the iterate moves away, the full step overshot (the shirt blew up
  // after 20 frames at 60 sweeps per substep).
  const double descent = coarse_force_.dot(coarse_step_), curvature = coarseCurvature(state, h);
  const double alpha = descent > 0.0 && curvature > 0.0 ? std::min(1.0, descent / curvature) : 0.0;
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int r = 0; r < rows; ++r) {
    const int i = system_.vertex_of[r];
    if (!contact_.held[i]) P.row(i) += alpha * coarse_step_.segment<3>(3 * aggregate_of_[i]).transpose();
  }
}

}  // namespace gp
