#pragma once
// Cloth self-contact search: the vertex-triangle and edge-edge pairs of one mesh closer than a radius (the pairs a
// solver keeps apart by a thickness; Bridson, Fedkiw and Anderson 2002, sec. 6, and VBD's offset contact). Broad
// phase: a uniform spatial hash of the primitives' boxes grown by the radius, kept as a sorted array of (cell,
// primitive) so the pairs come out in the same order whatever the threads. Pairs sharing a vertex are left out (a
// triangle with its own corner, edges meeting at a vertex): they are the mesh's own structure, not contact.

#include <array>
#include <cstdint>
#include <utility>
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
  /// edge-edge pairs by edge_a then edge_b. Allocates only when the pair counts grow past what they were.
  void find(const MatrixX3dR& X, double radius_m);

  const std::vector<PointTriangleContact>& pointTriangle() const { return point_triangle_; }
  const std::vector<EdgeEdgeContact>& edgeEdge() const { return edge_edge_; }
  /// #E x 2, each edge's vertices in ascending order.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }

 private:
  /// The cells of box [lo, hi] appended to cells_ as (cell key, primitive).
  void addBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int primitive);
  std::uint64_t cellKey(const Eigen::Vector3d& x) const;
  void findPointTriangle(const MatrixX3dR& X, double radius_m);
  void findEdgeEdge(const MatrixX3dR& X, double radius_m);

  MatrixX3iR F_;
  int num_vertices_;
  std::vector<std::array<int, 2>> edges_;
  double cell_m_ = 1.0;
  std::vector<std::pair<std::uint64_t, int>> cells_;  ///< (cell, primitive), sorted by cell
  std::vector<int> candidates_;
  std::vector<PointTriangleContact> point_triangle_;
  std::vector<EdgeEdgeContact> edge_edge_;
};

}  // namespace gp
