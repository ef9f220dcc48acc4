#pragma once
// Edge and 1-ring connectivity of a triangle mesh, built once and shared by every frame of a sequence
// (the topology of a simulated cloth never changes).

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Undirected edges, their faces, and each vertex's neighbours. Edge e joins edges(e, 0) < edges(e, 1);
/// edge_faces(e, 1) is -1 on a border edge. face_edges(f, k) is the edge from F(f, k) to F(f, (k + 1) % 3).
struct MeshTopology {
  int num_vertices = 0;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;       ///< #E x 2
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edge_faces;  ///< #E x 2
  MatrixX3iR face_edges;                                              ///< #F x 3
  std::vector<int> ring_start;  ///< #V + 1 offsets into `ring`
  std::vector<int> ring;        ///< neighbours of vertex i: ring[ring_start[i] .. ring_start[i + 1])
  std::vector<int> vertex_face_start;  ///< #V + 1 offsets into `vertex_faces`
  std::vector<int> vertex_faces;       ///< faces incident to each vertex
  std::vector<char> border_vertex;     ///< #V, 1 if the vertex is on a border edge

  bool isBorderEdge(int e) const { return edge_faces(e, 1) < 0; }
  int numEdges() const { return static_cast<int>(edges.rows()); }
};

/// Builds the topology of F over `num_vertices` vertices. Throws InputError naming the edge or vertex if F is not
/// an oriented 2-manifold with boundary: an index out of range or repeated in a face, an edge shared by more than
/// two faces, two faces using an edge in the same direction (inconsistent orientation), or a vertex whose faces do
/// not form a single fan (a "bowtie").
MeshTopology buildTopology(const MatrixX3iR& F, int num_vertices);

}  // namespace gp
