// XPBD's substep (xpbd_method.h).

#include "xpbd_method.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

#include "contact_planes.h"

namespace gp {

void XpbdMethod::build(const ClothState& state) {
  // Each free vertex to its nearest pin along the cloth (Dijkstra over the rest edges from all pins at once).
  const int n = static_cast<int>(state.X.rows());
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  for (const ClothEdge& e : state.edges) {
    adj[e.a].push_back({e.b, e.rest});
    adj[e.b].push_back({e.a, e.rest});
  }
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> nearest(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (int v : state.pinned) {
    dist[v] = 0.0;
    nearest[v] = v;
    queue.push({0.0, v});
  }
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (const auto& [w, len] : adj[v]) {
      if (d + len < dist[w]) {
        dist[w] = d + len;
        nearest[w] = nearest[v];
        queue.push({dist[w], w});
      }
    }
  }
  tethers_.clear();
  for (int v = 0; v < n; ++v) {
    if (state.inv_mass[v] != 0.0 && nearest[v] >= 0) tethers_.push_back({v, nearest[v], dist[v]});
  }
}

void XpbdMethod::substep(ClothState& state, double h, double u) {
  const std::array<int, 4>& edge_part = state.edge_part_begin;
  const std::array<int, 4>& bend_part = state.bend_part_begin;
  const int iterations = state.config.stretch_iterations;
  edge_lambda_.setZero(state.edges.size());
  for (int it = 0; it < iterations; ++it) {
    if (config_.long_range_attachments) solveTethers(state);
    inHalves(state.threads, [&](int p) { solveStretch(state, h, edge_part[p], edge_part[p + 1]); });
    solveStretch(state, h, edge_part[2], edge_part[3]);
    // Contacts between sweeps, every other one: after each sweep cost 40 % more time on the 10k shirt for the
    // same number of vertices inside (measured); none between sweeps lets the shirt slide off at 10 substeps.
    if (it % 2 == 0 && it + 1 < iterations) solveCollisions(state, u);
  }
  if (!state.tracking.empty()) solveTracking(state, u);
  inHalves(state.threads, [&](int p) { solveBending(state, h, bend_part[p], bend_part[p + 1]); });
  solveBending(state, h, bend_part[2], bend_part[3]);
  solveCollisions(state, u);
}

template <typename Work>
void XpbdMethod::inHalves(int threads, const Work& work) {
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int p = 0; p < 2; ++p) work(p);
}

void XpbdMethod::solveTethers(ClothState& state) const {
  MatrixX3dR& P = state.P;
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (size_t k = 0; k < tethers_.size(); ++k) {
    const Tether& t = tethers_[k];
    const Eigen::Vector3d d = P.row(t.vertex) - P.row(t.pin);
    const double len = d.norm();
    if (len > t.max_m) P.row(t.vertex) = P.row(t.pin) + (t.max_m / len) * d.transpose();
  }
}

void XpbdMethod::solveStretch(ClothState& state, double h, int begin, int end) {
  MatrixX3dR& P = state.P;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  const double alpha = state.material.stretch_compliance / (h * h);
  for (int k = begin; k < end; ++k) {
    const ClothEdge& e = state.edges[k];
    const double wa = inv_mass[e.a], wb = inv_mass[e.b];
    const double w = wa + wb;
    if (w == 0.0) continue;
    Eigen::Vector3d d = P.row(e.a) - P.row(e.b);
    const double len = d.norm();
    if (len < 1e-12) continue;
    d /= len;
    const double dlambda = -(len - e.rest + alpha * edge_lambda_[k]) / (w + alpha);
    edge_lambda_[k] += dlambda;
    P.row(e.a) += (wa * dlambda) * d.transpose();
    P.row(e.b) -= (wb * dlambda) * d.transpose();
  }
}

void XpbdMethod::solveBending(ClothState& state, double h, int begin, int end) const {
  MatrixX3dR& P = state.P;
  const Eigen::VectorXd& inv_mass = state.inv_mass;
  const double inv_h2 = 1.0 / (h * h);
  for (int k = begin; k < end; ++k) {
    const ClothBend& b = state.bends[k];
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double wsum = 0.0;
    for (int k = 0; k < 4; ++k) {
      c += b.K[k] * P.row(b.v[k]).transpose();
      wsum += inv_mass[b.v[k]] * b.K[k] * b.K[k];
    }
    const double norm = c.norm();
    if (wsum == 0.0 || norm < 1e-12) continue;
    const Eigen::Vector3d n = c / norm;  // dC/dx_k = K_k n
    const double dlambda = -(norm - b.rest_curvature) / (wsum + b.compliance * inv_h2);
    for (int k = 0; k < 4; ++k) P.row(b.v[k]) += (inv_mass[b.v[k]] * b.K[k] * dlambda) * n.transpose();
  }
}

void XpbdMethod::solveCollisions(ClothState& state, double u) const {
  MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
  const double thickness = state.material.thickness_m;
  const double mu = state.material.friction;
  const double h = state.config.frame_dt_s / state.config.substeps;
  const double max_correction = kMaxCorrectionSpeed * h;  // 5 mm at 20 substeps of 1/30 s
  auto respond = [&](int i, double distance, const Eigen::Vector3d& normal, const Eigen::Vector3d& surface_motion) {
    // A deep penetration (a limb closing on cloth) is resolved over several substeps: one large jump would tear
    // the cloth's edges and can throw a vertex through to the wrong side.
    const double depth = std::min(thickness - distance, max_correction);
    if (depth <= 0.0) return;
    Eigen::Vector3d p = P.row(i).transpose() + depth * normal;
    // Friction: remove (part of) the tangential motion relative to the collider surface.
    Eigen::Vector3d rel = (p - X.row(i).transpose()) - surface_motion;
    rel -= rel.dot(normal) * normal;
    const double t = rel.norm();
    if (t > 1e-15) p -= std::min(1.0, mu * depth / t) * rel;
    P.row(i) = p.transpose();
  };
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int i = 0; i < P.rows(); ++i) {
    if (state.inv_mass[i] == 0.0) continue;
    const Eigen::Vector3d x = P.row(i).transpose();
    for (const PlaneCollider& pl : state.planes) respond(i, pl.normal.dot(x) - pl.offset_m, pl.normal, Eigen::Vector3d::Zero());
    for (const SphereCollider& s : state.spheres) {
      double d;
      Eigen::Vector3d n, m;
      if (sphereContact(state, s, P.row(i).transpose(), u, d, n, m)) respond(i, d, n, m);
    }
    BodyContact contact;
    if (!state.body || !state.body->query(i, P.row(i).transpose(), contact)) continue;
    if (!contact.pinched) {
      respond(i, contact.distance_m, contact.normal, contact.surface_motion_m);
    } else {
      // Caught between two body parts: onto their mid-surface, with friction against their mean motion.
      const double t = std::clamp(-contact.distance_m, -max_correction, max_correction);
      P.row(i) += t * contact.normal.transpose();
      const Eigen::Vector3d rel = (P.row(i) - X.row(i)).transpose() - contact.surface_motion_m;
      const Eigen::Vector3d tangential = rel - rel.dot(contact.normal) * contact.normal;
      const double slide = tangential.norm();
      if (slide > 1e-15) P.row(i) -= std::min(1.0, mu * std::abs(t) / slide) * tangential.transpose();
    }
  }
}

}  // namespace gp
