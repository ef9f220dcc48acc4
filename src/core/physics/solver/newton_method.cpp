// Newton's substep (newton_method.h).

#include "newton_method.h"

#include <dlfcn.h>

#include <algorithm>
#include <cmath>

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

void NewtonMethod::build(const ClothState& state) {
  // Each block's place in the compressed values found once, so that assembly writes in place.
  buildImplicitSystem(state, system_);
  initContactPlanes(state, system_.k_edge, config_.contact_stiffness_n_m, contact_);
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  hessian_ = BlockMatrix();
  const auto block = [&](int vi, int vj) { return hessian_.block(system_.row_of[vi], system_.row_of[vj]); };
  diagonal_block_.resize(rows);
  for (int r = 0; r < rows; ++r) diagonal_block_[r] = block(system_.vertex_of[r], system_.vertex_of[r]);
  edge_blocks_.resize(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    edge_blocks_[e] = {block(edges[e].a, edges[e].b), block(edges[e].b, edges[e].a)};
  }
  bend_blocks_.resize(bends.size());
  for (size_t b = 0; b < bends.size(); ++b) {
    for (int i = 0; i < 4; ++i) {
      for (int j = 0; j < 4; ++j) bend_blocks_[b][4 * i + j] = block(bends[b].v[i], bends[b].v[j]);
    }
  }
  hessian_.finish(rows);
  llt_.analyzePattern(hessian_.matrix);
  gradient_.setZero(3 * rows);
  step_.setZero(3 * rows);
  trial_.setZero(state.X.rows(), 3);
}

void NewtonMethod::substep(ClothState& state, double h, double u) {
  selectContactPlanes(state, system_.vertex_of, config_.hold_pinched, u, contact_);
  system_.y = state.P;
  for (int it = 0; it < state.config.stretch_iterations; ++it) {
    assemble(state, h);
    {
      const SingleThreadedBlas one_thread;
      llt_.factorize(hessian_.matrix);
    }
    if (llt_.info() != Eigen::Success) throw InputError("newton: the Hessian is not positive definite");
    step_ = llt_.solve(-gradient_);
    if (!lineSearch(state, h)) {
      state.residual_m = 0.0;  // no decrease the energy's rounding can resolve: converged
      break;
    }
  }
  recordNormalForces(state, system_.vertex_of, contact_);
  if (!state.tracking.empty()) solveTracking(state, u);
  pushOutLateContacts(state, system_.vertex_of, &contact_.held, contact_.active, h, u);
}

void NewtonMethod::assemble(const ClothState& state, double h) {
  // Inertia, contact planes (the penalty where the vertex is inside now) and friction per vertex; springs with
  // their Hessian projected to be positive (compressive part dropped, as VBD's); Gauss-Newton bending.
  const MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const Eigen::VectorXd& mass = state.mass;
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const double inv_h2 = 1.0 / (h * h);
  const double thickness = state.material.thickness_m;
  const double mu = state.material.friction;
  const double static_slip = kFrictionStaticSpeed * h;
  const auto addBlock = [&](int b, const Eigen::Matrix3d& M) { hessian_.add(b, M); };
  const auto depthOf = [&](int i) {
    return thickness - (contact_.normal.row(i).dot(P.row(i)) - contact_.offset[i]);
  };
  const auto slideOf = [&](int i) {
    const Eigen::Vector3d n = contact_.normal.row(i).transpose();
    Eigen::Vector3d slide = (P.row(i) - X.row(i) - contact_.motion.row(i)).transpose();
    return Eigen::Vector3d(slide - slide.dot(n) * n);
  };
  Eigen::VectorXd& g = gradient_;
  hessian_.setZero();
  g.setZero();
  for (int r = 0; r < rows; ++r) {
    const int i = system_.vertex_of[r];
    Eigen::Matrix3d H = mass[i] * inv_h2 * Eigen::Matrix3d::Identity();
    if (!contact_.held[i]) {
      Eigen::Vector3d gi = mass[i] * inv_h2 * (P.row(i) - system_.y.row(i)).transpose();
      if (contact_.active[i]) {
        const Eigen::Vector3d n = contact_.normal.row(i).transpose();
        const double depth = depthOf(i);
        if (depth > 0.0) {
          gi -= contact_.stiffness[i] * depth * n;
          H += contact_.stiffness[i] * n * n.transpose();
        }
        if (mu * contact_.normal_force[i] > 0.0) {
          const Eigen::Vector3d slide = slideOf(i);
          const double w = mu * contact_.normal_force[i] * frictionWeight(slide.norm(), static_slip);
          gi += w * slide;
          H += w * (Eigen::Matrix3d::Identity() - n * n.transpose());
        }
      }
      g.segment<3>(3 * r) = gi;
    }
    addBlock(diagonal_block_[r], H);
  }
  // A held vertex does not move this substep: its row keeps only the diagonal, its gradient zero.
  const auto movable = [&](int v) { return system_.row_of[v] >= 0 && !contact_.held[v]; };
  for (size_t e = 0; e < edges.size(); ++e) {
    const ClothEdge& edge = edges[e];
    const Eigen::Vector3d d = (P.row(edge.a) - P.row(edge.b)).transpose();
    if (d.squaredNorm() < 1e-24) continue;
    Eigen::Vector3d force;
    Eigen::Matrix3d He;
    springTerms(d, edge.rest, system_.k_edge, force, He);
    const bool a = movable(edge.a), b = movable(edge.b);
    if (a) g.segment<3>(3 * system_.row_of[edge.a]) += force, addBlock(diagonal_block_[system_.row_of[edge.a]], He);
    if (b) g.segment<3>(3 * system_.row_of[edge.b]) -= force, addBlock(diagonal_block_[system_.row_of[edge.b]], He);
    if (a && b) addBlock(edge_blocks_[e][0], -He), addBlock(edge_blocks_[e][1], -He);
  }
  for (size_t bi = 0; bi < bends.size(); ++bi) {
    const ClothBend& bend = bends[bi];
    Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) curvature += bend.K[j] * P.row(bend.v[j]).transpose();
    const double len = curvature.norm();
    const Eigen::Vector3d off = curvature - (len > 1e-12 ? bend.rest_curvature / len : 0.0) * curvature;
    for (int i = 0; i < 4; ++i) {
      if (!movable(bend.v[i])) continue;
      g.segment<3>(3 * system_.row_of[bend.v[i]]) += system_.k_bend[bi] * bend.K[i] * off;
      for (int j = 0; j < 4; ++j) {
        if (!movable(bend.v[j])) continue;
        addBlock(bend_blocks_[bi][4 * i + j], system_.k_bend[bi] * bend.K[i] * bend.K[j] * Eigen::Matrix3d::Identity());
      }
    }
  }
}

bool NewtonMethod::lineSearch(ClothState& state, double h) {
  // The step of a piecewise model (the contact penalty switches inside it, friction turns from static to sliding,
  // the springs' compressive curvature is dropped) may overshoot.
  MatrixX3dR& P = state.P;
  const int rows = static_cast<int>(system_.vertex_of.size());
  const auto energy = [&](const MatrixX3dR& x) { return implicitEnergy(state, system_, contact_, x, h); };
  const double e0 = energy(P), slope = gradient_.dot(step_);
  double alpha = 1.0;
  bool accepted = false;
  for (int k = 0; k <= kMaxHalvings && !accepted; ++k, alpha *= 0.5) {
    trial_ = P;
    for (int r = 0; r < rows; ++r) trial_.row(system_.vertex_of[r]) += alpha * step_.segment<3>(3 * r).transpose();
    accepted = energy(trial_) <= e0 + kArmijo * alpha * slope;
    if (accepted) {
      P.swap(trial_);
      double moved = 0.0;
      for (int r = 0; r < rows; ++r) moved = std::max(moved, alpha * step_.segment<3>(3 * r).norm());
      state.residual_m = moved;
    }
  }
  return accepted;
}

}  // namespace gp
