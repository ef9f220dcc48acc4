#include "garment_prediction/core/physics/cloth_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "solver/cloth_constraints.h"
#include "solver/cloth_state.h"
#include "solver/substep_method.h"
#include "garment_prediction/core/mesh/spatial_order.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
constexpr double kMaxSpeed = 10.0;         // [m/s]
constexpr double kDeepM = 0.002;  // StepStats::num_deep counts vertices deeper than this [m]
// Body parts considered per vertex each frame: those it can reach at the speed limit, plus a margin [m].
constexpr double kCandidateMargin = 0.05;
}  // namespace

ClothSolver::ClothSolver(const TriangleMesh& rest, const ClothMaterial& material, const SolverConfig& config)
    : state_(std::make_unique<ClothState>()) {
  ClothState& state = *state_;
  state.material = material;
  state.config = config;
  validateMesh(rest, "cloth rest mesh");
  validateMaterial(state.material);
  validateSolverConfig(state.config);
  thread_choice_ = AdaptiveThreads(state.config.threads, state.config.adapt_threads);
  state.threads = thread_choice_.threads();
  F_ = rest.F;
  // The solver's own numbering: the vertices along a space-filling curve (the faces keep their order). The threads'
  // shares of a sweep are then regions of the cloth rather than interleaved vertices whose writes invalidate each
  // other's cache lines.
  const int n = static_cast<int>(rest.V.rows());
  to_outer_ = mortonOrder(rest.V);
  to_inner_.resize(n);
  for (int k = 0; k < n; ++k) to_inner_[to_outer_[k]] = k;
  TriangleMesh inner;
  inner.V.resize(n, 3);
  for (int k = 0; k < n; ++k) inner.V.row(k) = rest.V.row(to_outer_[k]);
  inner.F.resize(rest.F.rows(), 3);
  for (int f = 0; f < rest.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) inner.F(f, k) = to_inner_[rest.F(f, k)];
  }
  state.F = inner.F;
  const MatrixX3iR& F = state.F;
  MatrixX3dR& X = state.X;
  X = inner.V;
  state.P = X;
  Vel_.setZero(n, 3);
  // Lumped masses: a third of each incident triangle.
  Eigen::VectorXd& mass = state.mass;
  mass.setZero(n);
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
    const double m = state.material.density_kg_m2 * 0.5 * (b - a).cross(c - a).norm() / 3.0;
    for (int k = 0; k < 3; ++k) mass[F(f, k)] += m;
  }
  for (int v = 0; v < n; ++v) {
    // Its inverse mass would be infinite, and the vertex NaN within a few steps.
    if (!(mass[v] > 0)) throw InputError("cloth rest mesh: vertex " + std::to_string(to_outer_[v]) + " is in no face");
  }
  state.inv_mass = mass.cwiseInverse();
  // Faces around each vertex (CSR), to gather per-triangle forces without two threads writing one vertex.
  vertex_face_begin_.assign(n + 1, 0);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) ++vertex_face_begin_[F(f, k) + 1];
  }
  for (int v = 0; v < n; ++v) vertex_face_begin_[v + 1] += vertex_face_begin_[v];
  vertex_faces_.resize(3 * F.rows());
  std::vector<int> fill(vertex_face_begin_.begin(), vertex_face_begin_.end() - 1);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) vertex_faces_[fill[F(f, k)]++] = f;
  }
  face_force_.setZero(F.rows(), 3);
  buildConstraints(inner, state.material, state.edges, state.bends, &to_outer_);
  orderConstraints(state);
  method_ = makeSubstepMethod(state.config);
  method_->build(state);
  strain_.resize(state.edges.size());
  held_in_step_.assign(n, 0);
  publish();
}

ClothSolver::~ClothSolver() = default;

const std::vector<int>& ClothSolver::pinned() const { return pinned_; }
void ClothSolver::setPlanes(std::vector<PlaneCollider> planes) { state_->planes = std::move(planes); }
void ClothSolver::setSpheres(std::vector<SphereCollider> spheres) { state_->spheres = std::move(spheres); }
void ClothSolver::setBody(std::shared_ptr<BodyCollider> body, BodyPoseAt pose_at) {
  state_->body = std::move(body);
  pose_at_ = std::move(pose_at);
}
const MatrixX3dR& ClothSolver::positions() const { return X_out_; }

void ClothSolver::publish() {
  const int n = static_cast<int>(to_outer_.size());
  X_out_.resize(n, 3);
  Vel_out_.resize(n, 3);
  for (int k = 0; k < n; ++k) {
    X_out_.row(to_outer_[k]) = state_->X.row(k);
    Vel_out_.row(to_outer_[k]) = Vel_.row(k);
  }
}
const SolverConfig& ClothSolver::config() const { return state_->config; }
int ClothSolver::threadsInUse() const { return state_->threads; }
const ClothMaterial& ClothSolver::material() const { return state_->material; }

void ClothSolver::setPinned(const std::vector<int>& vertices) {
  ClothState& state = *state_;
  for (int v : vertices) {
    if (v < 0 || v >= state.X.rows()) throw InputError("pinned vertex " + std::to_string(v) + " is out of range");
  }
  state.inv_mass = state.mass.cwiseInverse();
  pinned_ = vertices;
  state.pinned.clear();
  for (const int v : vertices) state.pinned.push_back(to_inner_[v]);
  pin_from_.resize(state.pinned.size(), 3);
  for (size_t k = 0; k < state.pinned.size(); ++k) {
    pin_from_.row(k) = state.X.row(state.pinned[k]);
    state.inv_mass[state.pinned[k]] = 0.0;
  }
  pin_to_ = pin_from_;
  orderConstraints(state);
  method_->build(state);  // which vertices are free changed
}

void ClothSolver::setTracking(std::vector<TrackingWindow> windows) {
  ClothState& state = *state_;
  for (size_t w = 0; w < windows.size(); ++w) {
    TrackingWindow& t = windows[w];
    const std::string what = "tracking window " + std::to_string(w);
    if (t.vertices.size() != t.weights.size() || t.vertices.empty()) throw InputError(what + ": vertices and weights differ in number or are empty");
    double sum = 0.0;
    for (size_t k = 0; k < t.vertices.size(); ++k) {
      if (t.vertices[k] < 0 || t.vertices[k] >= state.X.rows()) throw InputError(what + ": vertex out of range");
      if (!(t.weights[k] >= 0) || !std::isfinite(t.weights[k])) throw InputError(what + ": negative or non-finite weight");
      sum += t.weights[k];
    }
    if (!(sum > 0)) throw InputError(what + ": weights sum to zero");
    for (double& x : t.weights) x /= sum;
    for (int& v : t.vertices) v = to_inner_[v];
  }
  state.tracking = std::move(windows);
  state.track_from = trackedAverages();
  state.track_to = state.track_from;
}

void ClothSolver::setTrackingTargets(const MatrixX3dR& targets) {
  ClothState& state = *state_;
  if (targets.rows() != static_cast<int>(state.tracking.size()) || !targets.allFinite()) {
    throw InputError("tracking targets: expected " + std::to_string(state.tracking.size()) + " finite rows, got " +
                     std::to_string(targets.rows()));
  }
  state.track_to = targets;
}

MatrixX3dR ClothSolver::trackedAverages() const {
  const std::vector<TrackingWindow>& tracking = state_->tracking;
  MatrixX3dR A = MatrixX3dR::Zero(tracking.size(), 3);
  for (size_t w = 0; w < tracking.size(); ++w) {
    const TrackingWindow& t = tracking[w];
    for (size_t k = 0; k < t.vertices.size(); ++k) A.row(w) += t.weights[k] * state_->X.row(t.vertices[k]);
  }
  return A;
}

void solveTracking(ClothState& state, double u) {
  // C = sum_k w_k p_k - target (per axis), grad_k = w_k: the XPBD step with zero compliance moves each vertex by
  // -w_k m_k^-1 C / sum_j w_j^2 m_j^-1. Pinned vertices (m^-1 = 0) stay.
  MatrixX3dR& P = state.P;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  for (size_t w = 0; w < state.tracking.size(); ++w) {
    const ClothSolver::TrackingWindow& t = state.tracking[w];
    Eigen::RowVector3d c = -((1.0 - u) * state.track_from.row(w) + u * state.track_to.row(w));
    double denom = 0.0;
    for (size_t k = 0; k < t.vertices.size(); ++k) {
      c += t.weights[k] * P.row(t.vertices[k]);
      denom += t.weights[k] * t.weights[k] * inv_mass[t.vertices[k]];
    }
    if (denom <= 0) continue;
    for (size_t k = 0; k < t.vertices.size(); ++k) {
      P.row(t.vertices[k]) -= (t.weights[k] * inv_mass[t.vertices[k]] / denom) * c;
    }
  }
}

void ClothSolver::setPinTargets(const MatrixX3dR& targets) {
  ClothState& state = *state_;
  if (targets.rows() != static_cast<int>(state.pinned.size()) || !targets.allFinite()) {
    throw InputError("pin targets: expected " + std::to_string(state.pinned.size()) + " finite rows, got " +
                     std::to_string(targets.rows()));
  }
  pin_to_ = targets;
}

void ClothSolver::applyForces(double h) {
  const ClothState& state = *state_;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  const Eigen::Vector3d g = state.config.gravity_m_s2;
  const double damp = std::exp(-state.material.damping_per_s * h);
  const bool aero = state.config.air_density_kg_m3 > 0 && (state.material.drag > 0 || state.material.lift > 0);
  if (aero) {
    // Per triangle, from the velocities before this substep's gravity (all triangles see the same state).
#pragma omp parallel for schedule(static) num_threads(state.threads)
    for (int f = 0; f < state.F.rows(); ++f) face_force_.row(f) = aerodynamicForce(f).transpose();
  }
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int i = 0; i < Vel_.rows(); ++i) {
    if (inv_mass[i] == 0.0) continue;
    Eigen::Vector3d v = Vel_.row(i).transpose();
    if (aero) {
      Eigen::Vector3d force = Eigen::Vector3d::Zero();
      for (int k = vertex_face_begin_[i]; k < vertex_face_begin_[i + 1]; ++k) {
        force += face_force_.row(vertex_faces_[k]);
      }
      v += (h * inv_mass[i] / 3.0) * force;
    }
    Vel_.row(i) = (damp * (v + h * g)).transpose();
  }
}

Eigen::Vector3d ClothSolver::aerodynamicForce(int f) const {
  const ClothState& state = *state_;
  const MatrixX3dR& X = state.X;
  const int a = state.F(f, 0), b = state.F(f, 1), c = state.F(f, 2);
  const Eigen::Vector3d xa = X.row(a), xb = X.row(b), xc = X.row(c);
  Eigen::Vector3d n = (xb - xa).cross(xc - xa);
  const double twice_area = n.norm();
  if (twice_area < 1e-20) return Eigen::Vector3d::Zero();
  n /= twice_area;
  const Eigen::Vector3d v_rel = wind_ - (Vel_.row(a) + Vel_.row(b) + Vel_.row(c)).transpose() / 3.0;
  const double speed2 = v_rel.squaredNorm();
  if (speed2 < 1e-12) return Eigen::Vector3d::Zero();
  const double vn = v_rel.dot(n);
  const double q = 0.5 * state.config.air_density_kg_m3 * 0.5 * twice_area;  // 1/2 rho A
  Eigen::Vector3d force = q * state.material.drag * std::abs(vn) * vn * n;
  // Lift: perpendicular to the relative wind, in the plane of wind and normal, ~ cos(theta) sin(theta).
  const Eigen::Vector3d across = v_rel.cross(n).cross(v_rel);
  const double across_norm = across.norm();
  if (across_norm > 1e-12) {
    const double speed = std::sqrt(speed2);
    const double cos_t = std::abs(vn) / speed;
    const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
    force += q * state.material.lift * speed2 * cos_t * sin_t * (across / across_norm) * (vn >= 0 ? 1.0 : -1.0);
  }
  return force;
}

void ClothSolver::setQuality(int substeps, int stretch_iterations) {
  ClothState& state = *state_;
  SolverConfig c = state.config;
  c.substeps = substeps;
  c.stretch_iterations = stretch_iterations;
  validateSolverConfig(c);
  state.config = c;
  method_->qualityChanged(state);
}

void ClothSolver::step() {
  ClothState& state = *state_;
  MatrixX3dR& X = state.X;
  MatrixX3dR& P = state.P;
  const auto t0 = std::chrono::steady_clock::now();
  const int n = state.config.substeps;
  const double h = state.config.frame_dt_s / n;
  state.late_contacts = 0;
  state.self_crossed = 0;
  state.times = StepTimes();
  std::fill(held_in_step_.begin(), held_in_step_.end(), 0);
  PartClock clock;
  if (state.body && pose_at_) {
    const auto start = pose_at_(0.0);
    state.body->setPose(start);
    state.body->setPose(start);  // twice: no surface motion before the first substep
    const auto end = pose_at_(1.0);
    state.body->selectCandidates(X, kCandidateMargin + kMaxSpeed * state.config.frame_dt_s, state.threads, &end);
  }
  clock.lap(state.times.contact_ms);
  for (int s = 1; s <= n; ++s) {
    const double u = static_cast<double>(s) / n;
    clock = PartClock();
    if (state.body && pose_at_) state.body->setPose(pose_at_(u));
    clock.lap(state.times.contact_ms);
    applyForces(h);
    P = X + h * Vel_;
    for (size_t k = 0; k < state.pinned.size(); ++k) P.row(state.pinned[k]) = (1.0 - u) * pin_from_.row(k) + u * pin_to_.row(k);
    if (method_->pushesPinsOutOfBody() && state.body) {  // (the implicit methods: why in substep_method.h)
      for (const int i : state.pinned) {
        BodyContact contact;
        if (state.body->query(i, P.row(i).transpose(), contact) && !contact.pinched && contact.distance_m < 0.0) {
          P.row(i) += ((state.material.thickness_m - contact.distance_m) * contact.normal).transpose();
        }
      }
    }
    method_->substep(state, h, u);
    if (const std::vector<char>* held = method_->held()) {
      for (size_t i = 0; i < held_in_step_.size(); ++i) held_in_step_[i] |= (*held)[i];
    }
    // Cloth never moves faster than this; a larger velocity is a collision or constraint artefact, and clamping
    // it keeps one bad projection from tunnelling a vertex through a collider in the next substep.
#pragma omp parallel for schedule(static) num_threads(state.threads)
    for (int i = 0; i < Vel_.rows(); ++i) {
      Vel_.row(i) = (P.row(i) - X.row(i)) / h;
      const double speed = Vel_.row(i).norm();
      if (speed > kMaxSpeed) Vel_.row(i) *= kMaxSpeed / speed;
    }
    X.swap(P);
  }
  for (size_t k = 0; k < state.pinned.size(); ++k) Vel_.row(state.pinned[k]).setZero();
  clock = PartClock();
  method_->endOfStep(state);
  clock.lap(state.times.self_ms);
  pin_from_ = pin_to_;
  state.track_from = state.track_to;
  for (SphereCollider& sphere : state.spheres) sphere.center_m += state.config.frame_dt_s * sphere.velocity_m_s;
  publish();
  stats_current_ = false;
  state.times.step_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  thread_choice_.record(state.times.step_ms);
  state.threads = thread_choice_.threads();
}

const StepStats& ClothSolver::lastStats() const {
  if (!stats_current_) updateStats();
  return stats_;
}

void ClothSolver::reset(const MatrixX3dR& X) {
  ClothState& state = *state_;
  if (X.rows() != state.X.rows() || !X.allFinite()) {
    throw InputError("reset: expected " + std::to_string(state.X.rows()) + " finite rows");
  }
  for (int k = 0; k < X.rows(); ++k) state.X.row(k) = X.row(to_outer_[k]);
  Vel_.setZero();
  method_->positionsReset();
  for (size_t k = 0; k < state.pinned.size(); ++k) pin_from_.row(k) = state.X.row(state.pinned[k]);
  pin_to_ = pin_from_;
  if (!state.tracking.empty()) {
    state.track_from = trackedAverages();
    state.track_to = state.track_from;
  }
  publish();
  stats_current_ = false;
}

void ClothSolver::updateStats() const {
  const ClothState& state = *state_;
  const MatrixX3dR& X = state.X;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  const std::vector<ClothEdge>& edges = state.edges;
  stats_ = StepStats();
  stats_current_ = true;
  stats_.residual_m = state.residual_m;
  stats_.num_late_contacts = state.late_contacts;
  stats_.num_self_pairs = state.self_pairs;
  stats_.num_self_pressed = state.self_pressed;
  stats_.num_self_crossed = state.self_crossed;
  stats_.times = state.times;
  pinched_.assign(X.rows(), 0);
  for (int i = 0; i < X.rows(); ++i) {
    const Eigen::Vector3d x = X.row(i).transpose();
    double depth = -std::numeric_limits<double>::infinity();
    for (const PlaneCollider& pl : state.planes) depth = std::max(depth, -(pl.normal.dot(x) - pl.offset_m));
    for (const SphereCollider& s : state.spheres) depth = std::max(depth, s.radius_m - (x - s.center_m).norm());
    BodyContact contact;
    if (state.body && state.body->query(i, x, contact)) {
      if (contact.pinched) {
        ++stats_.num_pinched;  // between two parts: not counted as inside the body
        pinched_[i] = 1;
      } else {
        depth = std::max(depth, -contact.distance_m);
      }
    }
    stats_.max_penetration_m = std::max(stats_.max_penetration_m, depth);
    if (depth > 0.0) ++stats_.num_inside;
    if (depth > kDeepM) {
      ++stats_.num_deep;
      if (!held_in_step_[i] && inv_mass[i] != 0.0) ++stats_.num_deep_unheld;
    }
  }
  stats_.num_held = static_cast<int>(std::count(held_in_step_.begin(), held_in_step_.end(), 1));
  for (size_t k = 0; k < edges.size(); ++k) {
    const ClothEdge& e = edges[k];
    const double strain = e.rest > 0 ? std::abs((X.row(e.a) - X.row(e.b)).norm() / e.rest - 1.0) : 0.0;
    strain_[k] = strain;
    stats_.max_stretch = std::max(stats_.max_stretch, strain);
    const bool held = pinched_[e.a] || pinched_[e.b] || held_in_step_[e.a] || held_in_step_[e.b];
    if (!held) stats_.max_stretch_unheld = std::max(stats_.max_stretch_unheld, strain);
    stats_.mean_stretch += strain / edges.size();
  }
  if (!strain_.empty()) {
    const auto p99 = strain_.begin() + (99 * strain_.size()) / 100;
    std::nth_element(strain_.begin(), p99, strain_.end());
    stats_.p99_stretch = *p99;
  }
}

double ClothSolver::kineticEnergy() const {
  const Eigen::VectorXd& mass = state_->mass;
  double e = 0.0;
  for (int i = 0; i < Vel_.rows(); ++i) e += 0.5 * mass[i] * Vel_.row(i).squaredNorm();
  return e;
}

double ClothSolver::mechanicalEnergy() const {
  const ClothState& state = *state_;
  const MatrixX3dR& X = state.X;
  const Eigen::VectorXd& mass = state.mass;
  double e = 0.0;
  for (int i = 0; i < X.rows(); ++i) {
    e += mass[i] * (0.5 * Vel_.row(i).squaredNorm() - state.config.gravity_m_s2.dot(X.row(i).transpose()));
  }
  return e;
}

}  // namespace gp
