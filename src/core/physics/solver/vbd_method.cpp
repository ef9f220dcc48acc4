// VBD's substep and sweeps (vbd_method.h); its coarse level, aggregates and pattern included, is in vbd_coarse.cpp.

#include "vbd_method.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "garment_prediction/core/physics/contour_untangling.h"

namespace gp {

void VbdMethod::build(const ClothState& state) {
  buildImplicitSystem(state, system_);
  initContactPlanes(state, system_.k_edge, config_.contact_stiffness_n_m, contact_);
  buildColouring(state);
  buildAggregates(state);
  buildCoarsePattern(state);
  buildVertexTables(state);
  const int n = static_cast<int>(state.X.rows());
  self_on_ = config_.self_collision;
  if (self_on_) {
    double k = config_.self_stiffness_n_m;
    if (k == 0.0) {  // as stiff as a vertex's springs on average, the body contact's floor (initContactPlanes)
      for (const double s : contact_.stiffness) k += s;
      k /= std::max(1, n);
    }
    self_.build(state.F, n, k, config_.self_thickness_m);
  }
  if (config_.untangle_rounds > 0 && self_on_) {
    crossings_ = std::make_unique<EdgeFaceCrossings>(state.F, n);
    pinned_flags_.assign(n, 0);
    for (const int i : state.pinned) pinned_flags_[i] = 1;
    fixed_.assign(n, 0);
  }
  x_iter_.setZero(n, 3);
  x_prev_.setZero(n, 3);
  const int window = config_.anderson_window;
  anderson_dr_.setZero(window > 0 ? 3 * n : 0, window);
  anderson_dg_.setZero(window > 0 ? 3 * n : 0, window);
  for (Eigen::VectorXd* v : {&anderson_r_, &anderson_r_prev_, &anderson_g_prev_, &anderson_plain_}) {
    v->setZero(window > 0 ? 3 * n : 0);
  }
}

void VbdMethod::buildColouring(const ClothState& state) {
  const int n = static_cast<int>(state.X.rows());
  std::vector<std::set<int>> neighbours(n);
  for (const ClothEdge& e : state.edges) {
    neighbours[e.a].insert(e.b);
    neighbours[e.b].insert(e.a);
  }
  for (const ClothBend& b : state.bends) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) {
        if (i != j) neighbours[b.v[i]].insert(b.v[j]);
      }
    }
  }
  stencil_begin_.assign(n + 1, 0);
  stencil_.clear();
  for (int v = 0; v < n; ++v) {
    stencil_.insert(stencil_.end(), neighbours[v].begin(), neighbours[v].end());
    stencil_begin_[v + 1] = static_cast<int>(stencil_.size());
  }
  colourVertices(state, false);
}

void VbdMethod::colourVertices(const ClothState& state, bool with_self) {
  // Greedy colouring in vertex order of the graph whose edges join vertices sharing an edge or a bending stencil
  // (and, with_self, a self-contact pair): a colour's vertices read only other colours' positions, so they update
  // in parallel, in any order, exactly.
  const int n = static_cast<int>(state.X.rows());
  vertex_colour_.assign(n, -1);
  int colours = 0;
  const auto mark = [&](int w, int v) {
    const int c = vertex_colour_[w];
    if (c < 0) return;
    if (c >= static_cast<int>(colour_mark_.size())) colour_mark_.resize(c + 1, -1);
    colour_mark_[c] = v;
  };
  colour_mark_.assign(colour_mark_.size(), -1);
  for (int v = 0; v < n; ++v) {
    for (int k = stencil_begin_[v]; k < stencil_begin_[v + 1]; ++k) mark(stencil_[k], v);
    if (with_self) self_.forEachPartner(v, [&](int w) { mark(w, v); });
    int c = 0;
    while (c < static_cast<int>(colour_mark_.size()) && colour_mark_[c] == v) ++c;
    vertex_colour_[v] = c;
    colours = std::max(colours, c + 1);
  }
  colour_begin_.assign(colours + 1, 0);
  for (int v = 0; v < n; ++v) {
    if (state.inv_mass[v] != 0.0) ++colour_begin_[vertex_colour_[v] + 1];
  }
  for (int c = 0; c < colours; ++c) colour_begin_[c + 1] += colour_begin_[c];
  colour_vertex_.resize(colour_begin_[colours]);
  colour_fill_.assign(colour_begin_.begin(), colour_begin_.end() - 1);
  for (int v = 0; v < n; ++v) {
    if (state.inv_mass[v] != 0.0) colour_vertex_[colour_fill_[vertex_colour_[v]]++] = v;
  }
}

void VbdMethod::buildVertexTables(const ClothState& state) {
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int n = static_cast<int>(state.X.rows());
  vertex_springs_.resize(system_.edge_inc.size());
  for (size_t k = 0; k < system_.edge_inc.size(); ++k) {
    const auto [e, sign] = system_.edge_inc[k];
    vertex_springs_[k] = {sign > 0 ? edges[e].b : edges[e].a, edges[e].rest};
  }
  step_check_m2_.assign(n, std::numeric_limits<double>::infinity());
  for (int v = 0; v < n; ++v) {
    for (int k = system_.edge_begin[v]; k < system_.edge_begin[v + 1]; ++k) {
      const double check = kStepCheckFraction * vertex_springs_[k].rest;
      step_check_m2_[v] = std::min(step_check_m2_[v], check * check);
    }
  }
  vertex_bends_.resize(system_.bend_inc.size());
  bend_hessian_.assign(n, 0.0);
  for (int v = 0; v < n; ++v) {
    for (int k = system_.bend_begin[v]; k < system_.bend_begin[v + 1]; ++k) {
      const auto [bi, slot] = system_.bend_inc[k];
      const double K = bends[bi].K[slot];
      vertex_bends_[k] = {bi, K, system_.k_bend[bi] * K, bends[bi].rest_curvature};
      bend_hessian_[v] += system_.k_bend[bi] * K * K;
    }
  }
  bend_curvature_.setZero(bends.size(), 3);
}

void VbdMethod::substep(ClothState& state, double h, double u) {
  MatrixX3dR& P = state.P;
  const int rows = static_cast<int>(system_.vertex_of.size());
  StepTimes& times = state.times;
  PartClock clock;
  if (config_.hold_pinched && config_.hold_release_stretch > 0.0) markStretchedHolds(state);
  selectContactPlanes(state, system_.vertex_of, config_.hold_pinched, u, contact_);
  clock.lap(times.contact_ms);
  if (self_on_) {
    self_.select(state.X, config_.self_query_m, config_.self_edge_query_m, state.threads);
    colourVertices(state, true);  // a pair's vertices in different colours: the sweeps stay Gauss-Seidel
    clock.lap(times.self_ms);
  }
  system_.y = P;
  x_prev_ = P;
  double omega = 1.0;
  const double rho = config_.chebyshev_rho;
  coarse_on_ = config_.coarse_correction && aggregates_ > 0;
  if (coarse_on_) {
    prepareCoarse(state, h);
    clock.lap(times.coarse_ms);
  }
  // Anderson acceleration of the iteration x -> G(x) (a sweep and the coarse correction): from the last m pairs of
  // changes of residual r = G(x) - x and of G(x), the next iterate is G(x_k) - dG theta with theta minimising
  // |r_k - dR theta|; kept if the energy is below the last kept iterate's, else G(x_k) (Peng et al. 2018; a plain
  // iteration never raised it in 1,200 on the walk).
  const int window = config_.anderson_window;
  const int dofs = 3 * static_cast<int>(state.X.rows());
  PositionsMap x(P.data(), dofs);
  const Eigen::Map<const Eigen::VectorXd> x_start(x_iter_.data(), dofs);
  int history = 0, slot = 0;
  bool extrapolated = false;
  double kept_energy = 0.0;
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    if (window > 0) {
      double e = energy(state, h);
      if (extrapolated && e > kept_energy) {
        x = anderson_plain_;
        history = 0;
        e = energy(state, h);
      }
      kept_energy = e;
    }
    x_iter_ = P;
    computeCurvatures(state);  // the coarse step and the extrapolation moved every vertex
    sweep(state, h);
    clock.lap(times.sweeps_ms);
    if (coarse_on_) {
      coarseCorrection(state, h);
      clock.lap(times.coarse_ms);
    }
    if (window > 0) {
      anderson_plain_ = x;
      anderson_r_ = x - x_start;
      if (it > 0) {
        anderson_dr_.col(slot) = anderson_r_ - anderson_r_prev_;
        anderson_dg_.col(slot) = x - anderson_g_prev_;
        slot = (slot + 1) % window;
        history = std::min(history + 1, window);
      }
      anderson_r_prev_ = anderson_r_;
      anderson_g_prev_ = x;
      extrapolated = history > 0 && extrapolate(x, history);
    }
    // Chebyshev: x_{k+1} = omega (x^_{k+1} - x_{k-1}) + x_{k-1}; not over the coarse correction, with which it
    // diverged on stiff cloth (a 1e7 N/m sheet thrown 10 cm up off a ball; fine with rho = 0). Over the Galerkin
    // coarse step it still did (the sheet torn 115 %), though on cotton it made 10 sweeps as good as 20.
    if (rho > 0 && !coarse_on_ && window == 0 && it >= kChebyshevDelay) {
      omega = it == kChebyshevDelay ? 2.0 / (2.0 - rho * rho) : 4.0 / (4.0 - rho * rho * omega);
    }
    double moved = 0.0;
#pragma omp parallel for schedule(static) num_threads(state.threads) reduction(max : moved)
    for (int r = 0; r < rows; ++r) {
      const int i = system_.vertex_of[r];
      if (contact_.held[i]) continue;
      const Eigen::RowVector3d next = omega * (P.row(i) - x_prev_.row(i)) + x_prev_.row(i);
      moved = std::max(moved, (next - x_iter_.row(i)).norm());
      x_prev_.row(i) = x_iter_.row(i);
      P.row(i) = next;
    }
    state.residual_m = moved;
  }
  if (extrapolated && energy(state, h) > kept_energy) x = anderson_plain_;
  if (self_on_) {
    state.self_pairs = self_.size();
    state.self_pressed = self_.pressed(P);
    state.self_crossed += self_.crossed();
  }
  clock.lap(times.sweeps_ms);
  recordNormalForces(state, system_.vertex_of, contact_);
  if (!state.tracking.empty()) solveTracking(state, u);
  if (!self_on_) {
    pushOutLateContacts(state, system_.vertex_of, &contact_.held, contact_.active, h, u);
  } else {
    // Not the vertices pressing another layer: pushed out of the body alone, they went through it.
    push_out_.clear();
    for (const int i : system_.vertex_of) {
      if (!self_.pressing(i, P)) push_out_.push_back(i);
    }
    pushOutLateContacts(state, push_out_, &contact_.held, contact_.active, h, u);
  }
  clock.lap(times.contact_ms);
}

void VbdMethod::endOfStep(ClothState& state) {
  if (!crossings_) return;
  UntangleConfig untangle;
  untangle.rounds = config_.untangle_rounds;
  untangle.step_m = config_.untangle_step_m;
  untangle.threads = state.threads;
  // Held cloth moves with the body parts that hold it (contact_planes.h): the untangling leaves it to them.
  for (size_t i = 0; i < fixed_.size(); ++i) fixed_[i] = pinned_flags_[i] | contact_.held[i];
  untangleCrossings(state.X, *crossings_, untangle, &fixed_);
}

void VbdMethod::markStretchedHolds(const ClothState& state) {
  const int n = static_cast<int>(state.X.rows());
  const double limit2 = config_.hold_release_stretch * config_.hold_release_stretch;
  contact_.release.resize(n);
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int i = 0; i < n; ++i) {
    char release = 0;
    for (int e = system_.edge_begin[i]; e < system_.edge_begin[i + 1] && !release; ++e) {
      const VertexSpring& spring = vertex_springs_[e];
      release = (state.X.row(i) - state.X.row(spring.other)).squaredNorm() > limit2 * spring.rest * spring.rest;
    }
    contact_.release[i] = release;
  }
}

bool VbdMethod::extrapolate(PositionsMap& x, int history) const {
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxAndersonWindow, kMaxAndersonWindow>;
  using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxAndersonWindow, 1>;
  Small normal(history, history);
  SmallVector rhs(history);
  for (int a = 0; a < history; ++a) {
    rhs[a] = anderson_dr_.col(a).dot(anderson_r_);
    for (int b = 0; b <= a; ++b) normal(a, b) = normal(b, a) = anderson_dr_.col(a).dot(anderson_dr_.col(b));
  }
  // (A relative ridge: the columns become nearly dependent as the iteration converges.)
  normal.diagonal().array() += 1e-12 * normal.diagonal().sum() + std::numeric_limits<double>::min();
  const SmallVector theta = normal.ldlt().solve(rhs);
  if (!theta.allFinite()) return false;
  x.noalias() -= anderson_dg_.leftCols(history) * theta;
  return true;
}

void VbdMethod::computeCurvatures(const ClothState& state) {
  // The sweeps then keep them current as vertices move.
  const int num_bends = static_cast<int>(state.bends.size());
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int b = 0; b < num_bends; ++b) {
    const ClothBend& bend = state.bends[b];
    Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) curvature += bend.K[j] * state.P.row(bend.v[j]).transpose();
    bend_curvature_.row(b) = curvature.transpose();
  }
}

void VbdMethod::sweep(ClothState& state, double h) {
  const int colours = static_cast<int>(colour_begin_.size()) - 1;
  split_.resize(colours, state.threads);
#pragma omp parallel num_threads(state.threads)
  {
    // (A smaller team than asked for takes the whole of each colour on its first thread.)
    const int team = omp_get_num_threads(), t = omp_get_thread_num();
    for (int c = 0; c < colours; ++c) {
      const int n = colour_begin_[c + 1] - colour_begin_[c];
      const auto [first, last] = team == split_.threads() ? split_.part(c, n, t) : std::pair{t == 0 ? 0 : n, n};
      const double start = omp_get_wtime();
      for (int k = colour_begin_[c] + first; k < colour_begin_[c] + last; ++k) relaxVertex(state, colour_vertex_[k], h);
      if (team == split_.threads()) split_.record(c, t, omp_get_wtime() - start);
#pragma omp barrier
    }
  }
  split_.rebalance();
}

void VbdMethod::relaxVertex(ClothState& state, int i, double h) {
  if (contact_.held[i]) return;
  Eigen::Vector3d dx = vertexStep(state, i, h);
  if (!dx.allFinite()) return;
  if (dx.squaredNorm() > step_check_m2_[i]) {
    // A long step may overshoot a model that is no longer valid there (compressed springs have no transverse
    // stiffness in it): kept only where it lowers the vertex's energy, halved until it does.
    const double before = localEnergy(state, i, Eigen::Vector3d::Zero(), h);
    int halvings = 0;
    while (localEnergy(state, i, dx, h) > before && halvings < kStepHalvings) dx *= 0.5, ++halvings;
    if (halvings == kStepHalvings && localEnergy(state, i, dx, h) > before) return;
  }
  state.P.row(i) += dx.transpose();
  // No two vertices of a colour share a bend, so its curvature is updated by one thread at a time.
  for (int b = system_.bend_begin[i]; b < system_.bend_begin[i + 1]; ++b) {
    bend_curvature_.row(vertex_bends_[b].bend) += vertex_bends_[b].K * dx.transpose();
  }
}

// Inlined into the sweep, where VBD spends most of its time: called there out of line it cost 2-3 % of a frame
// (the shirt, 4 x 20 sweeps without the coarse level).
[[gnu::always_inline]] inline void VbdMethod::elasticTerms(const ClothState& state, int i, double h, Eigen::Vector3d& g,
                                    Eigen::Matrix3d& H) const {
  const MatrixX3dR& P = state.P;
  const double inv_h2 = 1.0 / (h * h);
  const double mass = state.mass[i];
  const Eigen::Vector3d x = P.row(i).transpose();
  g = mass * inv_h2 * (x - system_.y.row(i).transpose());
  H = (mass * inv_h2 + bend_hessian_[i]) * Eigen::Matrix3d::Identity();  // bending: Gauss-Newton, k K^2 I
  for (int e = system_.edge_begin[i]; e < system_.edge_begin[i + 1]; ++e) {
    const VertexSpring& spring = vertex_springs_[e];
    const Eigen::Vector3d d = x - P.row(spring.other).transpose();
    if (d.squaredNorm() < 1e-24) continue;
    Eigen::Vector3d ge;
    Eigen::Matrix3d He;
    springTerms(d, spring.rest, system_.k_edge, ge, He);
    g += ge;
    H += He;
  }
  for (int b = system_.bend_begin[i]; b < system_.bend_begin[i + 1]; ++b) {
    const VertexBend& bend = vertex_bends_[b];
    const Eigen::Vector3d curvature = bend_curvature_.row(bend.bend).transpose();
    const double len = curvature.norm();
    const double keep = len > 1e-12 ? bend.rest_curvature / len : 0.0;
    g += (bend.w * (1.0 - keep)) * curvature;
  }
}

void VbdMethod::frictionTerms(const ClothState& state, int i, double h, Eigen::Vector3d& g, Eigen::Matrix3d& H) const {
  // Friction against the plane's motion, with the normal force lagged from the last substep (IPC, Li et al. 2020):
  // mu lambda f0(|slip|), a fixed potential over the substep, in both pieces. With the current penetration's force
  // instead, friction switched with the piece and the sweeps settled on a different path (37 mm from Newton's
  // solution of the same substeps on the walk, against 25 before the pieces were solved exactly).
  const double force = state.material.friction * contact_.normal_force[i];
  if (force <= 0.0) return;
  const Eigen::Vector3d n = contact_.normal.row(i).transpose();
  Eigen::Vector3d slip = (state.P.row(i) - state.X.row(i) - contact_.motion.row(i)).transpose();
  slip -= slip.dot(n) * n;
  const double w = force * frictionWeight(slip.norm(), kFrictionStaticSpeed * h);
  g += w * slip;
  H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
}

void VbdMethod::contactTerms(int i, double depth, Eigen::Vector3d& g, Eigen::Matrix3d& H) const {
  const Eigen::Vector3d n = contact_.normal.row(i).transpose();
  const double k = contact_.stiffness[i];
  g -= k * depth * n;
  H += k * n * n.transpose();
}

double VbdMethod::depthOf(const ClothState& state, int i) const {
  return state.material.thickness_m - (contact_.normal.row(i).dot(state.P.row(i)) - contact_.offset[i]);
}

inline Eigen::Vector3d VbdMethod::vertexStep(const ClothState& state, int i, double h) const {
  Eigen::Vector3d g;
  Eigen::Matrix3d H;
  elasticTerms(state, i, h, g, H);
  if (!self_on_) return bodyContactStep(state, i, h, g, H);
  // The self-contact pairs are piecewise quadratic too: those pressed where the vertex is, then any the step
  // presses, their quadratic taken from where it is, until the step presses no other (at most kSelfContactRounds).
  const Eigen::Vector3d x = state.P.row(i).transpose();
  std::array<Eigen::Vector3d, kSelfContactRounds> probes;
  int rounds = 0;
  while (true) {
    Eigen::Vector3d gs = g;
    Eigen::Matrix3d Hs = H;
    selfTerms(state, i, x, probes.data(), rounds, gs, Hs);
    const Eigen::Vector3d dx = bodyContactStep(state, i, h, gs, Hs);
    if (rounds == kSelfContactRounds || !selfPressesMore(state, i, x, probes.data(), rounds, x + dx)) return dx;
    probes[rounds++] = x + dx;
  }
}

inline Eigen::Vector3d VbdMethod::bodyContactStep(const ClothState& state, int i, double h, Eigen::Vector3d& g,
                                                  Eigen::Matrix3d& H) const {
  // The contact penalty is piecewise quadratic along the plane's normal, so the local model is convex and exactly
  // one piece's step is consistent. Linearising on the side the vertex is on instead cycled with period two across
  // the plane, every other sweep in contact (the residual stayed at 2.5 mm from 20 to 60 iterations).
  if (!contact_.active[i]) return -solveSpd3(H, g);
  frictionTerms(state, i, h, g, H);
  const Eigen::Vector3d free = -solveSpd3(H, g);
  const double depth = depthOf(state, i);
  if (depth - contact_.normal.row(i).dot(free) <= 0.0) return free;
  contactTerms(i, depth, g, H);
  return -solveSpd3(H, g);
}

inline double VbdMethod::localEnergy(const ClothState& state, int i, const Eigen::Vector3d& dx, double h) const {
  // The other vertices held: what the vertex's step must lower.
  const MatrixX3dR& P = state.P;
  const Eigen::Vector3d x = P.row(i).transpose() + dx;
  double e = vertexEnergy(state, system_, contact_, i, x, h);
  if (self_on_) e += selfEnergy(state, i, x);
  for (int k = system_.edge_begin[i]; k < system_.edge_begin[i + 1]; ++k) {
    const VertexSpring& spring = vertex_springs_[k];
    const double stretch = (x - P.row(spring.other).transpose()).norm() - spring.rest;
    e += 0.5 * system_.k_edge * stretch * stretch;
  }
  for (int k = system_.bend_begin[i]; k < system_.bend_begin[i + 1]; ++k) {
    const VertexBend& bend = vertex_bends_[k];
    const double off = (bend_curvature_.row(bend.bend).transpose() + bend.K * dx).norm() - bend.rest_curvature;
    e += 0.5 * system_.k_bend[bend.bend] * off * off;
  }
  return e;
}

void VbdMethod::selfTerms(const ClothState& state, int i, const Eigen::Vector3d& x, const Eigen::Vector3d* probes,
                          int num_probes, Eigen::Vector3d& g, Eigen::Matrix3d& H) const {
  self_.addTerms(i, x, probes, num_probes, [&](int v) { return state.P.row(v); }, g, H);
}

bool VbdMethod::selfPressesMore(const ClothState& state, int i, const Eigen::Vector3d& x,
                                const Eigen::Vector3d* probes, int num_probes, const Eigen::Vector3d& next) const {
  return self_.pressesMore(i, x, probes, num_probes, next, [&](int v) { return state.P.row(v); });
}

double VbdMethod::selfEnergy(const ClothState& state, int i, const Eigen::Vector3d& x) const {
  return self_.vertexEnergy(i, x, [&](int v) { return state.P.row(v); });
}

double VbdMethod::energy(const ClothState& state, double h) const {
  const double e = implicitEnergy(state, system_, contact_, state.P, h);
  return self_on_ ? e + self_.energy(state.P) : e;
}

}  // namespace gp
