// ClothSolver's Newton method (the contract: cloth_solver.h): VBD's energy minimised by global Newton steps.

#include <dlfcn.h>

#include <algorithm>
#include <cmath>

#include "cloth_solver_projective.h"
#include "solver/cloth_state.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
/// Armijo's sufficient decrease, and the halvings tried before an iteration gives up (its step is then below
/// what the energy's rounding can tell apart).
constexpr double kArmijo = 1e-4;
constexpr int kMaxHalvings = 12;

/// OpenBLAS (CHOLMOD's BLAS here) on one thread while in scope, if it is the BLAS loaded. Its worker threads spin
/// while they wait: beside another busy process a small factorisation ran 5-14x slower on two (the tests against
/// Newton: 28 s against 2 s, 66 s against 6 s).
class SingleThreadedBlas {
 public:
  SingleThreadedBlas() {
    get_ = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    set_ = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    if (get_ && set_) {
      saved_ = get_();
      set_(1);
    }
  }
  ~SingleThreadedBlas() {
    if (get_ && set_) set_(saved_);
  }
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  int (*get_)() = nullptr;
  void (*set_)(int) = nullptr;
  int saved_ = 1;
};
}  // namespace

void ImplicitMethods::buildNewton(const ClothState& state) {
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  // The Hessian's pattern: a 3x3 block per free vertex, per edge between two free vertices and per pair of free
  // vertices in a bending stencil; each block's place in the compressed values found once, so that assembly
  // writes in place.
  ImplicitState& pd = *pd_;
  const int rows = static_cast<int>(pd.vertex_of.size());
  const auto block = [&](int vi, int vj) { return pd.hessian.block(pd.row_of[vi], pd.row_of[vj]); };
  pd.diagonal_block.resize(rows);
  for (int r = 0; r < rows; ++r) pd.diagonal_block[r] = block(pd.vertex_of[r], pd.vertex_of[r]);
  pd.edge_blocks.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    pd.edge_blocks[e] = {block(edges[e].a, edges[e].b), block(edges[e].b, edges[e].a)};
  }
  pd.bend_blocks.resize(bends.size());
  for (size_t b = 0; b < bends.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) pd.bend_blocks[b][4 * i + j] = block(bends[b].v[i], bends[b].v[j]);
    }
  }
  pd.hessian.finish(rows);
  pd.newton_llt.analyzePattern(pd.hessian.matrix);
  pd.newton_gradient.setZero(3 * rows);
  pd.newton_step.setZero(3 * rows);
  pd.newton_trial.setZero(state.X.rows(), 3);
}

void ImplicitMethods::solveNewton(ClothState& state, double h, double u) {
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
  const auto addBlock = [&](int b, const Eigen::Matrix3d& M) { pd.hessian.add(b, M); };
  const auto depthOf = [&](const MatrixX3dR& x, int i) {
    return thickness - (pd.contact.normal.row(i).dot(x.row(i)) - pd.contact.offset[i]);
  };
  const auto slideOf = [&](const MatrixX3dR& x, int i) {
    const Eigen::Vector3d n = pd.contact.normal.row(i).transpose();
    Eigen::Vector3d slide = (x.row(i) - X.row(i) - pd.contact.motion.row(i)).transpose();
    return Eigen::Vector3d(slide - slide.dot(n) * n);
  };
  const auto energy = [&](const MatrixX3dR& x) { return implicitEnergy(state, pd, pd.contact, x, h); };  // the line search's objective
  Eigen::VectorXd& g = pd.newton_gradient;
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    // Assembly: inertia, contact planes (the penalty where the vertex is inside now) and friction per vertex;
    // springs with their Hessian projected to be positive (compressive part dropped, as VBD's); Gauss-Newton bending.
    pd.hessian.setZero();
    g.setZero();
    for (int r = 0; r < rows; ++r) {
      const int i = pd.vertex_of[r];
      Eigen::Matrix3d H = mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
      if (!pd.contact.held[i]) {
        Eigen::Vector3d gi = mass[i] * inv_h2 * (P.row(i) - pd.y.row(i)).transpose();
        if (pd.contact.active[i]) {
          const Eigen::Vector3d n = pd.contact.normal.row(i).transpose();
          const double depth = depthOf(P, i);
          if (depth > 0.0) {
            gi -= pd.contact.stiffness[i] * depth * n;
            H += pd.contact.stiffness[i] * n * n.transpose();
          }
          if (mu * pd.contact.normal_force[i] > 0.0) {
            const Eigen::Vector3d slide = slideOf(P, i);
            const double w = mu * pd.contact.normal_force[i] * frictionWeight(slide.norm(), static_slip);
            gi += w * slide;
            H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
          }
        }
        g.segment<3>(3 * r) = gi;
      }
      addBlock(pd.diagonal_block[r], H);
    }
    // A held vertex does not move this substep: its row keeps only the diagonal, its gradient zero.
    const auto movable = [&](int v) { return pd.row_of[v] >= 0 && !pd.contact.held[v]; };
    for (size_t e = 0; e < edges.size(); ++e) {
      const ClothEdge& edge = edges[e];
      const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
      if (d.squaredNorm() < 1e-24) continue;
      Eigen::Vector3d force;
      Eigen::Matrix3d He;
      springTerms(d, edge.rest, pd.k_edge, force, He);
      const bool a = movable(edge.a), b = movable(edge.b);
      if (a) g.segment<3>(3 * pd.row_of[edge.a]) += force, addBlock(pd.diagonal_block[pd.row_of[edge.a]], He);
      if (b) g.segment<3>(3 * pd.row_of[edge.b]) -= force, addBlock(pd.diagonal_block[pd.row_of[edge.b]], He);
      if (a && b) addBlock(pd.edge_blocks[e][0], -He), addBlock(pd.edge_blocks[e][1], -He);
    }
    for (size_t bi = 0; bi < bends.size(); ++bi) {
      const ClothBend& bend = bends[bi];
      Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
      for (int j = 0; j < 4; ++j) curvature += bend.K[j] * P.row(bend.v[j]).transpose();
      const double len = curvature.norm();
      const Eigen::Vector3d off = curvature - (len > 1e-12 ? bend.rest_curvature / len : 0.0) * curvature;
      for (int i = 0; i < 4; ++i) {
        if (!movable(bend.v[i])) continue;
        g.segment<3>(3 * pd.row_of[bend.v[i]]) += pd.k_bend[bi] * bend.K[i] * off;
        for (int j = 0; j < 4; ++j) {
          if (!movable(bend.v[j])) continue;
          addBlock(pd.bend_blocks[bi][4 * i + j], pd.k_bend[bi] * bend.K[i] * bend.K[j] * Eigen::Matrix3d::Identity());
        }
      }
    }
    {
      const SingleThreadedBlas one_thread;
      pd.newton_llt.factorize(pd.hessian.matrix);
    }
    if (pd.newton_llt.info() != Eigen::Success) throw InputError("newton: the Hessian is not positive definite");
    pd.newton_step = pd.newton_llt.solve(-g);
    // Backtracking on the energy: the step of a piecewise model (the contact penalty switches inside it, friction
    // turns from static to sliding, the springs' compressive curvature is dropped) may overshoot.
    const double e0 = energy(P), slope = g.dot(pd.newton_step);
    double alpha = 1.0;
    bool accepted = false;
    for (int k = 0; k <= kMaxHalvings && !accepted; ++k, alpha *= 0.5) {
      pd.newton_trial = P;
      for (int r = 0; r < rows; ++r) pd.newton_trial.row(pd.vertex_of[r]) += alpha * pd.newton_step.segment<3>(3 * r).transpose();
      accepted = energy(pd.newton_trial) <= e0 + kArmijo * alpha * slope;
      if (accepted) {
        P.swap(pd.newton_trial);
        double moved = 0.0;
        for (int r = 0; r < rows; ++r) moved = std::max(moved, alpha * pd.newton_step.segment<3>(3 * r).norm());
        state.residual_m = moved;
      }
    }
    if (!accepted) {
      state.residual_m = 0.0;  // no decrease the energy's rounding can resolve: converged
      break;
    }
  }
  recordNormalForces(state, pd.vertex_of, pd.contact);
  if (!state.tracking.empty()) solveTracking(state, u);
  pushOutLateContacts(state, pd.vertex_of, &pd.contact.held, pd.contact.active, h, u);
}

}  // namespace gp
