#pragma once
// Quadric-error-metric coarsening of one region of a mesh (paper sec. 3.2: the low-deformation region is simplified
// by QEM). Garland, Heckbert, "Surface simplification using quadric error metrics" (1997), through CGAL's
// Surface_mesh_simplification with its Garland-Heckbert plane policies.
//
// Only edges whose two faces are both in the region are collapsed; every other edge, and every border edge, is a
// constraint: a vertex on one keeps its position (CGAL's Constrained_placement), and an edge between two such
// vertices is never collapsed. So the rest of the mesh, the region's outline and the mesh borders are exactly kept.
// Collapses that would flip a face normal are refused (Bounded_normal_change_placement), and so are those that would
// make an edge longer than a bound (a coarse triangle spanning a joint cannot follow the cloth when the joint bends)
// or a face with a corner sharper than a bound (slivers).

#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct CoarseningLimits {
  double max_edge_m = 0.0;      ///< longest edge at a merged vertex [m]; 0 = unbounded
  double min_angle_deg = 10.0;  ///< sharpest corner of a face at a merged vertex [deg]
};

struct CoarsenedMesh {
  TriangleMesh mesh;
  std::vector<int> source_vertex;  ///< per output vertex: the input vertex it is (same position), or -1 if a collapse
                                   ///< placed it
  int removed_vertices = 0;
};

/// Removes up to `remove_vertices` vertices from the interior of the region {f : in_region[f] != 0} in order of
/// increasing quadric error (fewer if the region's interior runs out of collapsible edges or the limits refuse the
/// collapses). Throws InputError if the mesh is not a manifold polygon mesh or `in_region` does not have one entry per
/// face.
CoarsenedMesh coarsenRegion(const TriangleMesh& mesh, const std::vector<char>& in_region, int remove_vertices,
                            const CoarseningLimits& limits = {});

}  // namespace gp
