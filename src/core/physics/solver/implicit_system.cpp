// What the implicit methods share (implicit_system.h).

#include "implicit_system.h"

namespace gp {

void buildImplicitSystem(const ClothState& state, ImplicitSystem& system) {
  const int n = static_cast<int>(state.X.rows());
  system.row_of.assign(n, -1);
  system.vertex_of.clear();
  for (int v = 0; v < n; ++v) {
    if (state.inv_mass[v] != 0.0) {
      system.row_of[v] = static_cast<int>(system.vertex_of.size());
      system.vertex_of.push_back(v);
    }
  }
  system.k_edge = 1.0 / std::max(state.material.stretch_compliance, 1.0 / kMaxEdgeStiffness);
  system.k_bend.resize(state.bends.size());
  for (size_t b = 0; b < state.bends.size(); ++b) system.k_bend[b] = 1.0 / state.bends[b].compliance;
  auto csr = [n](std::vector<int>& begin, std::vector<std::pair<int, int>>& inc, const auto& each) {
    begin.assign(n + 1, 0);
    each([&](int v, int, int) { ++begin[v + 1]; });
    for (int v = 0; v < n; ++v) begin[v + 1] += begin[v];
    inc.resize(begin[n]);
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    each([&](int v, int index, int tag) { inc[fill[v]++] = {index, tag}; });
  };
  csr(system.edge_begin, system.edge_inc, [&](const auto& add) {
    for (size_t k = 0; k < state.edges.size(); ++k) {
      add(state.edges[k].a, static_cast<int>(k), 1);
      add(state.edges[k].b, static_cast<int>(k), -1);
    }
  });
  csr(system.bend_begin, system.bend_inc, [&](const auto& add) {
    for (size_t b = 0; b < state.bends.size(); ++b) {
      for (int i = 0; i < 4; ++i) add(state.bends[b].v[i], static_cast<int>(b), i);
    }
  });
}

double vertexEnergy(const ClothState& state, const ImplicitSystem& system, const ContactPlanes& contact, int i,
                    const Eigen::Vector3d& x, double h) {
  const double inv_h2 = 1.0 / (h * h);
  double e = 0.5 * state.mass[i] * inv_h2 * (x - system.y.row(i).transpose()).squaredNorm();
  if (contact.active[i]) {
    const Eigen::Vector3d n = contact.normal.row(i).transpose();
    const double depth = state.material.thickness_m - (n.dot(x) - contact.offset[i]);
    if (depth > 0.0) e += 0.5 * contact.stiffness[i] * depth * depth;
    Eigen::Vector3d slide = x - state.X.row(i).transpose() - contact.motion.row(i).transpose();
    slide -= slide.dot(n) * n;
    e += state.material.friction * contact.normal_force[i] * frictionPotential(slide.norm(), kFrictionStaticSpeed * h);
  }
  return e;
}

double implicitEnergy(const ClothState& state, const ImplicitSystem& system, const ContactPlanes& contact,
                      const MatrixX3dR& x, double h) {
  const std::vector<ClothEdge>& edges = state.edges;
  const std::vector<ClothBend>& bends = state.bends;
  const double vertices = orderedSum(static_cast<int>(system.vertex_of.size()), state.threads, [&](int r) {
    const int i = system.vertex_of[r];
    return contact.held[i] ? 0.0 : vertexEnergy(state, system, contact, i, x.row(i).transpose(), h);
  });
  const double springs = orderedSum(static_cast<int>(edges.size()), state.threads, [&](int e) {
    const double stretch = (x.row(edges[e].a) - x.row(edges[e].b)).norm() - edges[e].rest;
    return 0.5 * system.k_edge * stretch * stretch;
  });
  const double bending = orderedSum(static_cast<int>(bends.size()), state.threads, [&](int b) {
    const ClothBend& bend = bends[b];
    Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
    for (int j = 0; j < 4; ++j) curvature += bend.K[j] * x.row(bend.v[j]).transpose();
    const double off = curvature.norm() - bend.rest_curvature;
    return 0.5 * system.k_bend[b] * off * off;
  });
  return vertices + springs + bending;
}

}  // namespace gp
