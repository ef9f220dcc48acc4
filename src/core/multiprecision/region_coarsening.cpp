#include "garment_prediction/core/multiprecision/region_coarsening.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
namespace SMS = CGAL::Surface_mesh_simplification;
namespace PMP = CGAL::Polygon_mesh_processing;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using VertexIndex = Mesh::Vertex_index;

/// Smallest corner angle of triangle abc [rad] (0 for a degenerate one).
double minAngle(const K::Point_3& a, const K::Point_3& b, const K::Point_3& c) {
  const K::Point_3* p[3] = {&a, &b, &c};
  double smallest = M_PI;
  for (int k = 0; k < 3; ++k) {
    const K::Vector_3 u = *p[(k + 1) % 3] - *p[k], w = *p[(k + 2) % 3] - *p[k];
    smallest = std::min(smallest, std::atan2(std::sqrt(CGAL::cross_product(u, w).squared_length()), u * w));
  }
  return smallest;
}

/// Refuses collapses that would leave an edge longer than the limit at the new vertex, or a face around it with a
/// corner sharper than the limit (slivers).
template <class Base>
struct QualityPlacement : Base {
  QualityPlacement(const Base& base, const CoarseningLimits& limits)
      : Base(base),
        max_edge_sq(limits.max_edge_m > 0.0 ? limits.max_edge_m * limits.max_edge_m
                                            : std::numeric_limits<double>::infinity()),
        min_angle_rad(limits.min_angle_deg * M_PI / 180.0) {}
  template <typename Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& profile) const {
    const boost::optional<typename Profile::Point> p = Base::operator()(profile);
    if (!p) return p;
    const auto points = profile.vertex_point_map();
    for (const auto v : profile.link()) {
      if (CGAL::squared_distance(*p, get(points, v)) > max_edge_sq) return boost::none;
    }
    // The faces that remain around the merged vertex: those of v0 and v1 except the two on the collapsed edge.
    const Mesh& mesh = profile.surface_mesh();
    for (const VertexIndex end : {profile.v0(), profile.v1()}) {
      for (const Mesh::Halfedge_index h : CGAL::halfedges_around_target(end, mesh)) {
        if (mesh.is_border(h)) continue;
        const VertexIndex a = mesh.source(h), b = mesh.target(mesh.next(h));
        if (a == profile.v0() || a == profile.v1() || b == profile.v0() || b == profile.v1()) continue;
        if (minAngle(*p, get(points, b), get(points, a)) < min_angle_rad) return boost::none;
      }
    }
    return p;
  }
  double max_edge_sq;
  double min_angle_rad;
};

/// Keeps track of which input vertex each vertex is: a collapse placed at one end keeps that end's identity
/// (the constrained case); one placed elsewhere makes a new vertex (-1).
struct SourceVisitor : SMS::Edge_collapse_visitor_base<Mesh> {
  Mesh* mesh = nullptr;
  Mesh::Property_map<VertexIndex, int>* source = nullptr;
  int source0 = -1, source1 = -1;
  K::Point_3 p0, p1;  // copies: the profile's points refer to the mesh, which the collapse overwrites
  void OnCollapsing(const SMS::Edge_profile<Mesh>& profile, const boost::optional<K::Point_3>&) {
    source0 = (*source)[profile.v0()];
    source1 = (*source)[profile.v1()];
    p0 = profile.p0();
    p1 = profile.p1();
  }
  void OnCollapsed(const SMS::Edge_profile<Mesh>&, const VertexIndex& kept) {
    const K::Point_3& p = mesh->point(kept);
    (*source)[kept] = p == p0 ? source0 : p == p1 ? source1 : -1;
  }
};
}  // namespace

CoarsenedMesh coarsenRegion(const TriangleMesh& mesh, const std::vector<char>& in_region, int remove_vertices,
                            const CoarseningLimits& limits) {
  const int nf = static_cast<int>(mesh.F.rows());
  if (static_cast<int>(in_region.size()) != nf) {
    throw InputError("QEM coarsening: " + std::to_string(in_region.size()) + " face flags for " + std::to_string(nf) + " faces");
  }
  std::vector<K::Point_3> points;
  for (int i = 0; i < mesh.V.rows(); ++i) points.emplace_back(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
  std::vector<std::array<int, 3>> faces(nf);
  for (int f = 0; f < nf; ++f) faces[f] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
  if (!PMP::is_polygon_soup_a_polygon_mesh(faces)) throw InputError("QEM coarsening: the mesh is not a manifold polygon mesh");
  Mesh sm;
  // Vertices and faces keep their input order, so the property maps below can be filled by index.
  PMP::polygon_soup_to_polygon_mesh(points, faces, sm);
  auto source = sm.add_property_map<VertexIndex, int>("v:source", -1).first;
  for (VertexIndex v : sm.vertices()) source[v] = static_cast<int>(v.idx());
  auto region = sm.add_property_map<Mesh::Face_index, char>("f:region", 0).first;
  for (Mesh::Face_index f : sm.faces()) region[f] = in_region[f.idx()];
  auto constrained = sm.add_property_map<Mesh::Edge_index, bool>("e:constrained", true).first;
  for (Mesh::Edge_index e : sm.edges()) {
    const Mesh::Halfedge_index h = sm.halfedge(e), o = sm.opposite(h);
    constrained[e] = sm.is_border(h) || sm.is_border(o) || !region[sm.face(h)] || !region[sm.face(o)];
  }
  CoarsenedMesh out;
  if (remove_vertices > 0) {
    SMS::GarlandHeckbert_plane_policies<Mesh, K> gh(sm);
    using Constrained =
        SMS::Constrained_placement<SMS::GarlandHeckbert_plane_policies<Mesh, K>::Get_placement, decltype(constrained)>;
    using Placement = SMS::Bounded_normal_change_placement<QualityPlacement<Constrained>>;
    const Placement placement(QualityPlacement<Constrained>(Constrained(constrained, gh.get_placement()), limits));
    // Each interior collapse removes one vertex and three edges; the predicate stops below the threshold.
    const long threshold = static_cast<long>(sm.number_of_edges()) - 3L * remove_vertices + 1;
    const SMS::Count_stop_predicate<Mesh> stop(static_cast<size_t>(std::max(1L, threshold)));
    SourceVisitor visitor;
    visitor.mesh = &sm;
    visitor.source = &source;
    SMS::edge_collapse(
        sm, stop,
        CGAL::parameters::get_cost(gh.get_cost()).get_placement(placement).edge_is_constrained_map(constrained).visitor(visitor));
  }
  out.removed_vertices = static_cast<int>(mesh.V.rows() - sm.number_of_vertices());
  std::vector<int> index(sm.num_vertices(), -1);
  out.mesh.V.resize(sm.number_of_vertices(), 3);
  int n = 0;
  for (VertexIndex v : sm.vertices()) {
    const K::Point_3& p = sm.point(v);
    out.mesh.V.row(n) << p.x(), p.y(), p.z();
    out.source_vertex.push_back(source[v]);
    index[v.idx()] = n++;
  }
  out.mesh.F.resize(sm.number_of_faces(), 3);
  int f = 0;
  for (Mesh::Face_index face : sm.faces()) {
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(sm.halfedge(face), sm)) out.mesh.F(f, k++) = index[v.idx()];
    ++f;
  }
  return out;
}

}  // namespace gp
