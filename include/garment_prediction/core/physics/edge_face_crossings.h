#pragma once
// Where a triangle mesh passes through itself: each edge that pierces a face it shares no vertex with (the pairs
// whose union is the mesh's self-intersection contour, Volino and Magnenat-Thalmann 2006). Broad phase: a uniform
// grid hashed into buckets, each face in the buckets of the cells its box meets, each edge testing the faces of the
// cells its box meets; narrow phase: the segment against the triangle.

#include <array>
#include <cstdint>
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

  /// Every crossing at positions X (#V x 3 [m]), by edge then face, on up to `threads` threads (the result does not
  /// depend on it). Throws InputError on a size mismatch, a position that is not finite, or a face whose box spans
  /// more than 4,096 cells (the cloth has blown apart).
  const std::vector<EdgeFaceCrossing>& find(const MatrixX3dR& X, int threads = 1);
  /// The crossings at X when only the vertices whose `moved` entry (one per vertex) is non-zero have moved since
  /// the last find() or update(): what find(X) gives, in its order, with the pairs that have no moved vertex taken
  /// from the last result and only the others tested (an untangling round moves the few vertices near the
  /// contour). Without an earlier whole search (none, or the last one threw) it is find(X). Throws as find() does, and
  /// on a size mismatch of `moved`.
  const std::vector<EdgeFaceCrossing>& update(const MatrixX3dR& X, const std::vector<char>& moved);

  /// #E x 2, each edge's vertices in ascending order.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  /// Each edge's faces (one or two; -1 for none).
  const std::vector<std::array<int, 2>>& edgeFaces() const { return edge_faces_; }
  const MatrixX3iR& faces() const { return F_; }

 private:
  MatrixX3iR F_;
  int num_vertices_;
  /// Faces into the buckets of a grid at X (bucket_begin_, bucket_items_); their boxes into face_lo_, face_hi_.
  /// Returns the bucket mask.
  std::uint32_t fillGrid(const MatrixX3dR& X);
  /// Appends to `out` edge e's crossings with the faces of its cells for which accept(face) holds, once each, by
  /// face. Never throws after fillGrid(X): an edge's box lies in its faces' boxes, whose spans fillGrid checked.
  template <class Accept>
  void crossEdge(const MatrixX3dR& X, int e, std::uint32_t mask, const Accept& accept,
                 std::vector<EdgeFaceCrossing>& out) const;
  /// Visits the buckets of the cells the box [lo, hi] meets; throws if it spans too many.
  template <class Visit>
  void forEachBucket(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint32_t mask,
                     const Visit& visit) const;
  void checkPositions(const MatrixX3dR& X) const;

  std::vector<std::array<int, 2>> edges_, edge_faces_;
  std::vector<std::array<int, 3>> face_edges_;
  double cell_m_ = 1.0;
  bool searched_ = false;
  std::vector<EdgeFaceCrossing> previous_;  ///< update()'s scratch: the last result
  std::vector<char> near_moved_;            ///< update()'s scratch: an unmoved edge near a moved face
  std::vector<int> bucket_begin_, bucket_items_, fill_;  ///< per bucket, its faces (CSR); find()'s scratch
  MatrixX3dR face_lo_, face_hi_;                          ///< each face's box at the last find()
  std::vector<EdgeFaceCrossing> crossings_;
  std::vector<std::vector<EdgeFaceCrossing>> chunk_crossings_;  ///< find()'s scratch: each run of edges' crossings
};

}  // namespace gp
