#include "garment_prediction/core/mesh/mesh_processing.h"

#include <cmath>

#include <CGAL/Complex_2_in_triangulation_3.h>
#include <CGAL/Random.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Polygon_mesh_processing/clip.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/make_surface_mesh.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

Mesh toCgal(const TriangleMesh& m) {
  std::vector<Point> points;
  points.reserve(m.V.rows());
  for (int i = 0; i < m.V.rows(); ++i) points.emplace_back(m.V(i, 0), m.V(i, 1), m.V(i, 2));
  std::vector<std::array<std::size_t, 3>> faces;
  faces.reserve(m.F.rows());
  for (int f = 0; f < m.F.rows(); ++f) {
    faces.push_back({std::size_t(m.F(f, 0)), std::size_t(m.F(f, 1)), std::size_t(m.F(f, 2))});
  }
  Mesh out;
  if (!PMP::is_polygon_soup_a_polygon_mesh(faces)) throw InputError("mesh is not a manifold polygon mesh");
  PMP::polygon_soup_to_polygon_mesh(points, faces, out);
  return out;
}

TriangleMesh fromCgal(const Mesh& mesh) {
  TriangleMesh out;
  out.V.resize(mesh.number_of_vertices(), 3);
  std::vector<int> index(mesh.num_vertices(), -1);
  int n = 0;
  for (Mesh::Vertex_index v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    out.V.row(n) << p.x(), p.y(), p.z();
    index[v.idx()] = n++;
  }
  out.F.resize(mesh.number_of_faces(), 3);
  int f = 0;
  for (Mesh::Face_index face : mesh.faces()) {
    int k = 0;
    for (Mesh::Vertex_index v : CGAL::vertices_around_face(mesh.halfedge(face), mesh)) out.F(f, k++) = index[v.idx()];
    ++f;
  }
  return out;
}
}  // namespace

TriangleMesh meshImplicitSurface(const ImplicitFunction& f, const Eigen::Vector3d& inside_point,
                                 double bounding_radius_m, double facet_size_m, double approximation_m) {
  using Tr = CGAL::Surface_mesh_default_triangulation_3;
  using C2t3 = CGAL::Complex_2_in_triangulation_3<Tr>;
  using GT = Tr::Geom_traits;
  using Function = std::function<GT::FT(GT::Point_3)>;
  using Surface = CGAL::Implicit_surface_3<GT, Function>;
  if (!(f(inside_point) < 0.0)) throw InputError("implicit surface: the inside point is not inside");
  const Function shifted = [&](GT::Point_3 p) {
    return f(Eigen::Vector3d(p.x(), p.y(), p.z()) + inside_point);
  };
  // The mesher seeds its initial points from CGAL's default random generator: fix it for reproducible meshes.
  CGAL::get_default_random() = CGAL::Random(0);
  Tr tr;
  C2t3 c2t3(tr);
  const Surface surface(shifted, GT::Sphere_3(CGAL::ORIGIN, bounding_radius_m * bounding_radius_m), 1e-6);
  const CGAL::Surface_mesh_default_criteria_3<Tr> criteria(30.0, facet_size_m, approximation_m);
  CGAL::make_surface_mesh(c2t3, surface, criteria, CGAL::Manifold_tag());
  Mesh mesh;
  CGAL::facets_in_complex_2_to_triangle_mesh(c2t3, mesh);
  TriangleMesh out = fromCgal(mesh);
  for (int i = 0; i < out.V.rows(); ++i) out.V.row(i) += inside_point.transpose();
  return out;
}

TriangleMesh clipByPlane(const TriangleMesh& mesh, const Eigen::Vector3d& n, double d) {
  Mesh m = toCgal(mesh);
  PMP::clip(m, K::Plane_3(n.x(), n.y(), n.z(), d), PMP::parameters::clip_volume(false));
  PMP::keep_largest_connected_components(m, 1);
  m.collect_garbage();
  return fromCgal(m);
}

TriangleMesh remeshIsotropic(const TriangleMesh& mesh, double target_edge_m, int iterations) {
  Mesh m = toCgal(mesh);
  PMP::isotropic_remeshing(faces(m), target_edge_m, m,
                           PMP::parameters::number_of_iterations(iterations).number_of_relaxation_steps(3));
  m.collect_garbage();
  return fromCgal(m);
}

double edgeLengthForVertexCount(double area_m2, int vertices) {
  // Equilateral triangles of edge L: area sqrt(3)/4 L^2 each, about 2 faces per vertex.
  return std::sqrt(2.0 * area_m2 / (std::sqrt(3.0) * std::max(vertices, 1)));
}

TriangleMesh remeshToVertexCount(const TriangleMesh& mesh, int vertices, int iterations) {
  double edge = edgeLengthForVertexCount(surfaceArea(mesh), vertices);
  const TriangleMesh first = remeshIsotropic(mesh, edge, iterations);
  edge *= std::sqrt(static_cast<double>(first.V.rows()) / vertices);
  return remeshIsotropic(mesh, edge, iterations);
}

bool isManifoldOriented(const TriangleMesh& mesh) {
  try {
    const Mesh m = toCgal(mesh);
    return CGAL::is_valid_polygon_mesh(m) && m.number_of_faces() == static_cast<std::size_t>(mesh.F.rows());
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace gp
