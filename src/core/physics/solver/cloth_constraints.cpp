// The rest mesh's constraints and their order (cloth_constraints.h).

#include "cloth_constraints.h"

#include <algorithm>
#include <map>
#include <utility>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

double cotangent(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  const double s = u.cross(v).norm();
  return s > 1e-20 ? u.dot(v) / s : 0.0;
}

}  // namespace

void buildConstraints(const TriangleMesh& rest, const ClothMaterial& material, std::vector<ClothEdge>& edges,
                      std::vector<ClothBend>& bends, const std::vector<int>* name_of) {
  const auto name = [&](int v) { return std::to_string(name_of ? (*name_of)[v] : v); };
  // Edges with their (up to two) opposite vertices.
  const MatrixX3iR& F = rest.F;
  std::map<std::pair<int, int>, std::array<int, 2>> opposite;
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3), c = F(f, (k + 2) % 3);
      auto it = opposite.find({std::min(a, b), std::max(a, b)});
      if (it == opposite.end()) {
        opposite[{std::min(a, b), std::max(a, b)}] = {c, -1};
      } else if (it->second[1] < 0) {
        it->second[1] = c;
      } else {
        throw InputError("cloth rest mesh: edge " + name(a) + "-" + name(b) + " has more than two faces");
      }
    }
  }
  edges.clear();
  bends.clear();
  for (const auto& e : opposite) {
    const int a = e.first.first, b = e.first.second;
    edges.push_back({a, b, (rest.V.row(a) - rest.V.row(b)).norm()});
    if (e.second[1] < 0 || material.bend_stiffness_nm <= 0) continue;
    // Isometric bending (Bergou et al. 2006): x0, x1 the edge, x2, x3 the opposite vertices.
    const Eigen::Vector3d x0 = rest.V.row(a), x1 = rest.V.row(b), x2 = rest.V.row(e.second[0]),
                          x3 = rest.V.row(e.second[1]);
    const Eigen::Vector3d e0 = x1 - x0, e1 = x2 - x0, e2 = x3 - x0, e3 = x2 - x1, e4 = x3 - x1;
    const double c01 = cotangent(e0, e1), c02 = cotangent(e0, e2), c03 = cotangent(-e0, e3), c04 = cotangent(-e0, e4);
    const double area = 0.5 * (e0.cross(e1).norm() + e0.cross(e2).norm());
    if (area <= 0) continue;
    ClothBend bend;
    bend.v = {a, b, e.second[0], e.second[1]};
    bend.K = {c03 + c04, c01 + c02, -c01 - c03, -c02 - c04};
    bend.rest_curvature = (bend.K[0] * x0 + bend.K[1] * x1 + bend.K[2] * x2 + bend.K[3] * x3).norm();
    bend.compliance = area / (3.0 * material.bend_stiffness_nm);
    bends.push_back(bend);
  }
}

void orderConstraints(ClothState& state) {
  const MatrixX3dR& X = state.X;
  std::vector<ClothEdge>& edges = state.edges;
  std::vector<ClothBend>& bends = state.bends;
  // Gauss-Seidel propagates support along the order it visits constraints: visit them from where the cloth is
  // held towards where it hangs, so one sweep carries the load the whole way. Held = pinned vertices (hop
  // distance from them) or, with no pins, the top of the cloth (cloth on a body hangs from its highest parts).
  const int n = static_cast<int>(X.rows());
  std::vector<double> key(n);
  if (!state.pinned.empty()) {
    std::vector<std::vector<int>> adj(n);
    for (const ClothEdge& e : edges) {
      adj[e.a].push_back(e.b);
      adj[e.b].push_back(e.a);
    }
    std::vector<int> hops(n, n), queue;
    for (int v : state.pinned) {
      hops[v] = 0;
      queue.push_back(v);
    }
    for (size_t q = 0; q < queue.size(); ++q) {
      for (int w : adj[queue[q]]) {
        if (hops[w] > hops[queue[q]] + 1) {
          hops[w] = hops[queue[q]] + 1;
          queue.push_back(w);
        }
      }
    }
    for (int v = 0; v < n; ++v) key[v] = hops[v];
  } else {
    for (int v = 0; v < n; ++v) key[v] = -X(v, 1);
  }
  // Two halves for the two threads, split across the direction support flows in (so each half still sweeps from
  // where it is held): along the pins' longest extent (a flag's pole: top and bottom halves), or with no pins
  // along the longest horizontal extent (a garment: left and right). Constraints within one half run in
  // parallel with the other half's; those spanning both run after, in order. The split depends only on the
  // rest mesh, so results do not depend on the thread count.
  int axis = 0;
  if (!state.pinned.empty()) {
    Eigen::Vector3d lo = X.row(state.pinned[0]).transpose(), hi = lo;
    for (int v : state.pinned) {
      lo = lo.cwiseMin(X.row(v).transpose());
      hi = hi.cwiseMax(X.row(v).transpose());
    }
    (hi - lo).maxCoeff(&axis);
  } else {
    const Eigen::Vector3d extent = X.colwise().maxCoeff() - X.colwise().minCoeff();
    axis = extent.z() > extent.x() ? 2 : 0;
  }
  std::vector<double> coord(n);
  for (int v = 0; v < n; ++v) coord[v] = X(v, axis);
  std::vector<double> sorted = coord;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double median = sorted[n / 2];
  std::vector<int> half(n);
  for (int v = 0; v < n; ++v) half[v] = coord[v] < median ? 0 : 1;
  auto part = [&](const auto& verts) {
    int p = half[verts[0]];
    for (int v : verts) if (half[v] != p) return 2;
    return p;
  };
  auto edge_part = [&](const ClothEdge& e) { return part(std::array<int, 2>{e.a, e.b}); };
  auto edge_key = [&](const ClothEdge& e) { return std::min(key[e.a], key[e.b]); };
  std::stable_sort(edges.begin(), edges.end(), [&](const ClothEdge& x, const ClothEdge& y) {
    const int px = edge_part(x), py = edge_part(y);
    return px != py ? px < py : edge_key(x) < edge_key(y);
  });
  auto bend_key = [&](const ClothBend& b) { return std::min(key[b.v[0]], key[b.v[1]]); };
  std::stable_sort(bends.begin(), bends.end(), [&](const ClothBend& x, const ClothBend& y) {
    const int px = part(x.v), py = part(y.v);
    return px != py ? px < py : bend_key(x) < bend_key(y);
  });
  state.edge_part_begin.fill(static_cast<int>(edges.size()));
  state.bend_part_begin.fill(static_cast<int>(bends.size()));
  for (int k = static_cast<int>(edges.size()) - 1; k >= 0; --k) {
    for (int p = edge_part(edges[k]); p >= 0; --p) state.edge_part_begin[p] = k;
  }
  for (int k = static_cast<int>(bends.size()) - 1; k >= 0; --k) {
    for (int p = part(bends[k].v); p >= 0; --p) state.bend_part_begin[p] = k;
  }
}

}  // namespace gp
