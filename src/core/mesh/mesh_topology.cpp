#include "garment_prediction/core/mesh/mesh_topology.h"

#include <algorithm>
#include <array>
#include <numeric>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
std::string edgeName(int a, int b) { return "edge (" + std::to_string(a) + ", " + std::to_string(b) + ")"; }

/// Union-find root with path halving.
int root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}
}  // namespace

MeshTopology buildTopology(const MatrixX3iR& F, int num_vertices) {
  const int nf = static_cast<int>(F.rows());
  MeshTopology t;
  t.num_vertices = num_vertices;
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      if (F(f, k) < 0 || F(f, k) >= num_vertices) {
        throw InputError("face " + std::to_string(f) + " has vertex index " + std::to_string(F(f, k)) +
                         " outside [0, " + std::to_string(num_vertices) + ")");
      }
    }
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2)) {
      throw InputError("face " + std::to_string(f) + " repeats a vertex");
    }
  }
  // Every half-edge as (min, max, face, corner); sorting groups the half-edges of each undirected edge.
  std::vector<std::array<int, 4>> half(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      half[3 * f + k] = {std::min(a, b), std::max(a, b), f, k};
    }
  }
  std::sort(half.begin(), half.end());
  t.face_edges.resize(nf, 3);
  std::vector<std::array<int, 4>> edges;  // a, b, face0, face1
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j][0] == half[i][0] && half[j][1] == half[i][1]) ++j;
    const int a = half[i][0], b = half[i][1];
    if (j - i > 2) throw InputError("non-manifold mesh: " + edgeName(a, b) + " is shared by " + std::to_string(j - i) + " faces");
    if (j - i == 2) {
      const auto& h0 = half[i];
      const auto& h1 = half[i + 1];
      if (F(h0[2], h0[3]) == F(h1[2], h1[3])) {
        throw InputError("inconsistently oriented mesh: faces " + std::to_string(h0[2]) + " and " + std::to_string(h1[2]) +
                         " use " + edgeName(a, b) + " in the same direction");
      }
    }
    const int e = static_cast<int>(edges.size());
    edges.push_back({a, b, half[i][2], j - i == 2 ? half[i + 1][2] : -1});
    for (size_t h = i; h < j; ++h) t.face_edges(half[h][2], half[h][3]) = e;
    i = j;
  }
  const int ne = static_cast<int>(edges.size());
  t.edges.resize(ne, 2);
  t.edge_faces.resize(ne, 2);
  t.border_vertex.assign(num_vertices, 0);
  std::vector<int> degree(num_vertices, 0);
  for (int e = 0; e < ne; ++e) {
    t.edges.row(e) << edges[e][0], edges[e][1];
    t.edge_faces.row(e) << edges[e][2], edges[e][3];
    ++degree[edges[e][0]];
    ++degree[edges[e][1]];
    if (edges[e][3] < 0) t.border_vertex[edges[e][0]] = t.border_vertex[edges[e][1]] = 1;
  }
  t.ring_start.assign(num_vertices + 1, 0);
  for (int v = 0; v < num_vertices; ++v) t.ring_start[v + 1] = t.ring_start[v] + degree[v];
  t.ring.resize(t.ring_start.back());
  std::vector<int> fill(t.ring_start.begin(), t.ring_start.end() - 1);
  for (int e = 0; e < ne; ++e) {
    t.ring[fill[edges[e][0]]++] = edges[e][1];
    t.ring[fill[edges[e][1]]++] = edges[e][0];
  }
  t.vertex_face_start.assign(num_vertices + 1, 0);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) ++t.vertex_face_start[F(f, k) + 1];
  }
  std::partial_sum(t.vertex_face_start.begin(), t.vertex_face_start.end(), t.vertex_face_start.begin());
  t.vertex_faces.resize(t.vertex_face_start.back());
  fill.assign(t.vertex_face_start.begin(), t.vertex_face_start.end() - 1);
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) t.vertex_faces[fill[F(f, k)]++] = f;
  }
  // A manifold vertex's faces form one fan: joined across the interior edges at the vertex, they are connected.
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  for (int v = 0; v < num_vertices; ++v) {
    const int begin = t.vertex_face_start[v], end = t.vertex_face_start[v + 1];
    if (end - begin < 2) continue;
    for (int i = begin; i < end; ++i) {
      const int f = t.vertex_faces[i];
      for (int k = 0; k < 3; ++k) {
        const int e = t.face_edges(f, k);
        if ((t.edges(e, 0) == v || t.edges(e, 1) == v) && t.edge_faces(e, 1) >= 0) {
          parent[root(parent, t.edge_faces(e, 0))] = root(parent, t.edge_faces(e, 1));
        }
      }
    }
    const int r = root(parent, t.vertex_faces[begin]);
    for (int i = begin + 1; i < end; ++i) {
      if (root(parent, t.vertex_faces[i]) != r) {
        throw InputError("non-manifold mesh: the faces around vertex " + std::to_string(v) + " form more than one fan");
      }
    }
    for (int i = begin; i < end; ++i) parent[t.vertex_faces[i]] = t.vertex_faces[i];
  }
  return t;
}

}  // namespace gp
