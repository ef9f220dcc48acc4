#pragma once
// Where a triangle mesh passes through itself: each edge that pierces a face it shares no vertex with (the pairs
// whose union is the mesh's self-intersection contour, Volino and Magnenat-Thalmann 2006). Broad phase: a uniform
// grid hashed into buckets, each face in the buckets of the cells its box meets, each edge testing the faces of the
// cells its box meets; narrow phase: the segment against the triangle.

#include <array>
#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Edge `edge` (EdgeFaceCrossings::edges) through face `face`, at `t` along it from its first vertex to its second.
struct EdgeFaceCrossing {
  int edge, face;
  double t;
};

class EdgeFaceCrossings {
 public:
  /// The faces F (#F x 3, indices below num_vertices). Throws InputError on an index out of range.
  EdgeFaceCrossings(const MatrixX3iR& F, int num_vertices);

  /// Every crossing at positions X (#V x 3 [m]), by edge then face. Throws InputError on a size mismatch, a position
  /// that is not finite, or a face whose box spans more than 4,096 cells (the cloth has blown apart).
  const std::vector<EdgeFaceCrossing>& find(const MatrixX3dR& X);

  /// #E x 2, each edge's vertices in ascending order.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  /// Each edge's faces (one or two; -1 for none).
  const std::vector<std::array<int, 2>>& edgeFaces() const { return edge_faces_; }
  const MatrixX3iR& faces() const { return F_; }

 private:
  MatrixX3iR F_;
  int num_vertices_;
  std::vector<std::array<int, 2>> edges_, edge_faces_;
  std::vector<int> bucket_begin_, bucket_items_, fill_;  ///< per bucket, its faces (CSR); find()'s scratch
  MatrixX3dR face_lo_, face_hi_;                          ///< each face's box at the last find()
  std::vector<EdgeFaceCrossing> crossings_;
};

}  // namespace gp
