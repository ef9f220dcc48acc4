#include "garment_prediction/core/multiprecision/adaptive_loop.h"

#include <cmath>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
/// The corner of face f opposite its edge e.
int oppositeCorner(const MatrixX3iR& F, const MeshTopology& t, int f, int e) {
  for (int k = 0; k < 3; ++k) {
    if (F(f, k) != t.edges(e, 0) && F(f, k) != t.edges(e, 1)) return F(f, k);
  }
  return -1;
}
}  // namespace

RefinedMesh refineLoopRedGreen(const TriangleMesh& mesh, const MeshTopology& topology, const std::vector<char>& refine,
                               const LoopConfig& config) {
  const MatrixX3iR& F = mesh.F;
  const int nv = static_cast<int>(mesh.V.rows()), nf = static_cast<int>(F.rows()), ne = topology.numEdges();
  if (static_cast<int>(refine.size()) != nf) {
    throw InputError("Loop refinement: " + std::to_string(refine.size()) + " face flags for " + std::to_string(nf) + " faces");
  }
  // Red-green closure: a face with two or more split edges is split 1-to-4 as well.
  std::vector<char> red(refine.begin(), refine.end()), split(ne, 0);
  for (bool changed = true; changed;) {
    changed = false;
    for (int e = 0; e < ne; ++e) {
      split[e] = red[topology.edge_faces(e, 0)] || (topology.edge_faces(e, 1) >= 0 && red[topology.edge_faces(e, 1)]);
    }
    for (int f = 0; f < nf; ++f) {
      if (red[f]) continue;
      const int n_split = split[topology.face_edges(f, 0)] + split[topology.face_edges(f, 1)] + split[topology.face_edges(f, 2)];
      if (n_split >= 2) red[f] = 1, changed = true;
    }
  }
  std::vector<int> new_index(ne, -1);
  int n_new = 0;
  for (int e = 0; e < ne; ++e) {
    if (split[e]) new_index[e] = nv + n_new++;
  }

  RefinedMesh out;
  out.from_source.num_sources = nv;
  std::vector<char> fan_red(nv, 1);
  for (int f = 0; f < nf; ++f) {
    if (!red[f]) fan_red[F(f, 0)] = fan_red[F(f, 1)] = fan_red[F(f, 2)] = 0;
  }
  for (int v = 0; v < nv; ++v) {
    const int begin = topology.ring_start[v], n = topology.ring_start[v + 1] - begin;
    if (config.smooth_original_vertices && fan_red[v] && !topology.border_vertex[v] && n >= 3) {
      const double c = 0.375 + 0.25 * std::cos(2.0 * M_PI / n);
      const double beta = (0.625 - c * c) / n;
      std::vector<std::pair<int, double>> row{{v, 1.0 - n * beta}};
      for (int r = 0; r < n; ++r) row.emplace_back(topology.ring[begin + r], beta);
      out.from_source.addRow(row);
    } else {
      out.from_source.addRow({{v, 1.0}});
    }
  }
  for (int e = 0; e < ne; ++e) {
    if (!split[e]) continue;
    const int a = topology.edges(e, 0), b = topology.edges(e, 1);
    if (topology.isBorderEdge(e)) {
      out.from_source.addRow({{a, 0.5}, {b, 0.5}});
    } else {
      const int c = oppositeCorner(F, topology, topology.edge_faces(e, 0), e);
      const int d = oppositeCorner(F, topology, topology.edge_faces(e, 1), e);
      out.from_source.addRow({{a, 0.375}, {b, 0.375}, {c, 0.125}, {d, 0.125}});
    }
  }
  out.from_source.apply(mesh.V, out.mesh.V);

  std::vector<Eigen::Vector3i> faces;
  faces.reserve(nf + 3 * static_cast<size_t>(n_new));
  for (int f = 0; f < nf; ++f) {
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    const int m0 = new_index[topology.face_edges(f, 0)], m1 = new_index[topology.face_edges(f, 1)],
              m2 = new_index[topology.face_edges(f, 2)];
    if (red[f]) {
      faces.emplace_back(a, m0, m2);
      faces.emplace_back(m0, b, m1);
      faces.emplace_back(m2, m1, c);
      faces.emplace_back(m0, m1, m2);
      ++out.num_red;
    } else if (m0 >= 0 || m1 >= 0 || m2 >= 0) {
      // Rotate so that the split edge runs from p to q; r is the corner opposite it.
      const int k = m0 >= 0 ? 0 : m1 >= 0 ? 1 : 2;
      const int p = F(f, k), q = F(f, (k + 1) % 3), r = F(f, (k + 2) % 3), m = new_index[topology.face_edges(f, k)];
      faces.emplace_back(p, m, r);
      faces.emplace_back(m, q, r);
      ++out.num_green;
    } else {
      faces.emplace_back(a, b, c);
    }
  }
  out.mesh.F.resize(static_cast<int>(faces.size()), 3);
  for (size_t f = 0; f < faces.size(); ++f) out.mesh.F.row(f) = faces[f].transpose();
  return out;
}

}  // namespace gp
