#pragma once
// What a simulated cloth frame is judged by as a truth (the ground-truth issue's targets): edge strain against the
// rest mesh (tears: edges over 1.5x and 2x their rest length) and self-intersecting face pairs.

#include <array>
#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct ClothQuality {
  double max_strain = 0.0;  ///< max over edges of |len / rest - 1|
  double p99_strain = 0.0;  ///< its 99th percentile over edges
  int edges_over_1_5 = 0;   ///< edges longer than 1.5x their rest length
  int edges_over_2 = 0;     ///< edges longer than twice their rest length
  /// Face pairs crossing each other (countSelfIntersections), -1 when not counted.
  long self_intersections = -1;
};

/// Edges and rest lengths of a rest mesh, fixed once for every frame of its sequence.
class ClothQualityMeter {
 public:
  /// Throws InputError if `rest` is not a valid mesh or has an edge of zero rest length.
  explicit ClothQualityMeter(const TriangleMesh& rest);

  /// The figures of positions X (#V x 3 [m], the rest mesh's vertex order); self-intersections only if asked
  /// (a CGAL pass: about as costly as a solver step on a 10k garment). Throws InputError on a wrong row count.
  ClothQuality measure(const MatrixX3dR& X, bool self_intersections) const;
  int numEdges() const { return static_cast<int>(rest_m_.size()); }

 private:
  MatrixX3iR F_;
  int num_vertices_;
  std::vector<std::array<int, 2>> edges_;
  std::vector<double> rest_m_;
  mutable std::vector<double> strain_;
};

}  // namespace gp
