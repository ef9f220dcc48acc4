#pragma once
// Cloth self-contact search: the vertex-triangle and edge-edge pairs of one mesh closer than a radius (the pairs a
// solver keeps apart by a thickness; Bridson, Fedkiw and Anderson 2002, sec. 6, and VBD's offset contact). Broad
// phase: a uniform grid hashed into buckets (vertices for the vertex-triangle pairs, edges' boxes for the edge-edge
// ones), each candidate's box tested before its distance. Pairs sharing a vertex are left out (a triangle with its
// own corner, edges meeting at a vertex): they are the mesh's own structure, not contact. Those one ring apart are
// kept: a crumpled fan of triangles crosses itself there (a vertex through its neighbour's triangle).

#include <array>
#include <cstdint>
#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Vertex `vertex` near face `face`: its closest point there (barycentric), and their distance [m].
struct PointTriangleContact {
  int vertex, face;
  Eigen::Vector3d barycentric;
  double distance_m;
};

/// Edges `edge_a` < `edge_b` (SelfContactFinder::edges) near each other: the closest points' parameters along each
/// (from its first vertex to its second) and their distance [m].
struct EdgeEdgeContact {
  int edge_a, edge_b;
  double s, t;
  double distance_m;
};

class SelfContactFinder {
 public:
  /// The faces F (#F x 3, indices below num_vertices) whose contacts are looked for; edges are theirs, each once.
  /// Throws InputError on an index out of range.
  SelfContactFinder(const MatrixX3iR& F, int num_vertices);

  /// Every pair closer than radius_m (> 0) at positions X (#V x 3 [m]), vertex-triangle pairs by vertex then face,
  /// edge-edge pairs by edge_a then edge_b, on up to `threads` threads (the pairs do not depend on it). Throws
  /// InputError if a triangle or edge spans more than 4,096 cells of the grid (the cloth has blown apart).
  void find(const MatrixX3dR& X, double radius_m, int threads = 1);
  /// The same with a radius of each kind: vertex-triangle pairs closer than point_triangle_m, edge-edge pairs
  /// closer than edge_edge_m (both > 0).
  void find(const MatrixX3dR& X, double point_triangle_m, double edge_edge_m, int threads);

  const std::vector<PointTriangleContact>& pointTriangle() const { return point_triangle_; }
  const std::vector<EdgeEdgeContact>& edgeEdge() const { return edge_edge_; }
  /// #E x 2, each edge's vertices in ascending order.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }

 private:
  /// A grid cell's integer coordinates and its bucket.
  using Cell = std::array<std::int64_t, 3>;
  Cell cellOf(const Eigen::Vector3d& x) const;
  std::uint32_t bucketOf(const Cell& c) const;
  /// Throws InputError if the box [lo, hi] spans more cells than a search can visit (a cloth blown apart).
  void checkSpan(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const char* what) const;
  void findPointTriangle(const MatrixX3dR& X, double radius_m, int threads);
  void findEdgeEdge(const MatrixX3dR& X, double radius_m, int threads);

  MatrixX3iR F_;
  int num_vertices_;
  std::vector<std::array<int, 2>> edges_;
  double cell_m_ = 1.0;
  std::uint32_t bucket_mask_ = 0;
  std::vector<int> bucket_begin_, bucket_items_;  ///< per bucket, the primitives in it (CSR)
  std::vector<std::uint32_t> entries_;            ///< scratch: each vertex's bucket, or each edge's (no repeats)
  std::vector<int> entry_begin_, fill_;           ///< scratch: the edges' runs in entries_, the buckets' fill
  std::vector<Cell> vertex_cell_;
  /// A vertex as the vertex-triangle search reads it from its bucket.
  struct BucketVertex {
    double x, y, z;
    int index;
    Cell cell;
  };
  std::vector<BucketVertex> bucket_vertices_;  ///< parallel to bucket_items_ (vertex-triangle search)
  /// Parallel to bucket_items_, in float: the vertices' x, y, z, or the edges' boxes' low then high corners. A
  /// candidate is tested against the query's box on these first, without a branch, then exactly.
  std::vector<float> packed_[6];
  MatrixX3dR edge_lo_, edge_hi_;  ///< each edge's box
  std::vector<Cell> edge_cell_;   ///< the cell of its low corner
  std::vector<PointTriangleContact> point_triangle_;
  std::vector<EdgeEdgeContact> edge_edge_;
};

}  // namespace gp
