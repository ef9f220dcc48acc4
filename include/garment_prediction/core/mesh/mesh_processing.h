#pragma once
// Mesh processing on top of CGAL (surface meshing of implicit functions, plane clipping, isotropic
// remeshing). CGAL stays in the source file; these signatures use the package's own mesh type.

#include <functional>

#include <Eigen/Core>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Signed distance-like function: negative inside, positive outside, zero on the surface [m].
using ImplicitFunction = std::function<double(const Eigen::Vector3d&)>;

/// Meshes the zero set of `f` (CGAL surface mesher, manifold output). `inside_point` must satisfy f < 0 and
/// the surface must lie within `bounding_radius_m` of it. facet_size_m bounds the triangles' circumradius,
/// approximation_m their distance to the surface. Throws InputError if inside_point is not inside.
/// Reproducible for the same input in a fresh process (the mesher orders ties by memory address).
TriangleMesh meshImplicitSurface(const ImplicitFunction& f, const Eigen::Vector3d& inside_point,
                                 double bounding_radius_m, double facet_size_m, double approximation_m);

/// Removes the part of the mesh on the positive side of the plane n . x + d = 0 (surface clip, the result is
/// open along the cut) and keeps the largest connected component.
TriangleMesh clipByPlane(const TriangleMesh& mesh, const Eigen::Vector3d& n, double d);

/// Isotropic remeshing to `target_edge_m` (CGAL), border edges kept on the border.
TriangleMesh remeshIsotropic(const TriangleMesh& mesh, double target_edge_m, int iterations);

/// Edge length [m] at which a mesh of area `area_m2` has about `vertices` vertices (equilateral triangles).
double edgeLengthForVertexCount(double area_m2, int vertices);

/// Isotropic remeshing to about `vertices` vertices: the edge length from the area, corrected once for what the
/// first remeshing produced. Depends only on the input mesh (CGAL's Surface_mesh works on indices), unlike
/// meshImplicitSurface, whose mesher orders its work by object addresses.
TriangleMesh remeshToVertexCount(const TriangleMesh& mesh, int vertices, int iterations);

/// True if the mesh is a valid, manifold, consistently oriented polygon mesh (CGAL's validity and
/// orientation checks; boundaries allowed).
bool isManifoldOriented(const TriangleMesh& mesh);

}  // namespace gp
