#include "garment_prediction/core/garment/garment_binding.h"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Polygon_mesh_processing/locate.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<Mesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
}  // namespace

GarmentBinding bindGarment(const SmplBody& body, const MatrixX3dR& G, BindingBody at) {
  if (G.rows() == 0) throw InputError("garment binding: the garment has no vertices");
  if (!G.allFinite()) throw InputError("garment binding: a garment vertex is not finite");
  // The template is the shaped rest body at betas 0 to the bit (v_template + shapedirs 0).
  const MatrixX3dR& B = at == BindingBody::kTemplate ? body.model().v_template : body.restVertices();
  const MatrixX3iR& F = body.model().faces;

  // The body as a face graph with faces in the model's order, so face indices map back.
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vi(B.rows());
  for (int i = 0; i < B.rows(); ++i) vi[i] = mesh.add_vertex(K::Point_3(B(i, 0), B(i, 1), B(i, 2)));
  std::vector<int> face_of(F.rows(), -1);
  for (int f = 0; f < F.rows(); ++f) {
    const Mesh::Face_index fi = mesh.add_face(vi[F(f, 0)], vi[F(f, 1)], vi[F(f, 2)]);
    if (fi == Mesh::null_face()) throw InputError("garment binding: the body mesh is not manifold at face " + std::to_string(f));
    face_of[fi.idx()] = f;
  }
  Tree tree(faces(mesh).first, faces(mesh).second, mesh);
  tree.accelerate_distance_queries();

  GarmentBinding out;
  const int n = static_cast<int>(G.rows());
  out.body_face.resize(n);
  out.barycentric.resize(n, 3);
  out.offset_m.resize(n, 3);
  Eigen::MatrixXd W(n, kNumJoints);
  for (int i = 0; i < n; ++i) {
    const K::Point_3 q(G(i, 0), G(i, 1), G(i, 2));
    const auto hit = tree.closest_point_and_primitive(q);
    const int f = face_of[hit.second.idx()];
    const Eigen::Vector3d a = B.row(F(f, 0)), b = B.row(F(f, 1)), c = B.row(F(f, 2));
    const Eigen::Vector3d p(hit.first.x(), hit.first.y(), hit.first.z());
    // Barycentric coordinates of the closest point (inside the triangle by construction; clamp round-off).
    const Eigen::Vector3d v0 = b - a, v1 = c - a, v2 = p - a;
    const double d00 = v0.dot(v0), d01 = v0.dot(v1), d11 = v1.dot(v1), d20 = v2.dot(v0), d21 = v2.dot(v1);
    const double den = d00 * d11 - d01 * d01;
    Eigen::Vector3d bc(1.0 / 3, 1.0 / 3, 1.0 / 3);
    if (den > 1e-30) {
      const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
      bc = Eigen::Vector3d(1.0 - v - w, v, w).cwiseMax(0.0);
      bc /= bc.sum();
    }
    const Eigen::Vector3d anchor = bc[0] * a + bc[1] * b + bc[2] * c;
    out.body_face[i] = f;
    out.barycentric.row(i) = bc.transpose();
    out.offset_m.row(i) = (G.row(i).transpose() - anchor).transpose();
    out.max_distance_m = std::max(out.max_distance_m, out.offset_m.row(i).norm());
    W.row(i) = bc[0] * body.model().weights.row(F(f, 0)) + bc[1] * body.model().weights.row(F(f, 1)) +
               bc[2] * body.model().weights.row(F(f, 2));
  }
  out.weights = sparsifyWeights(W);
  return out;
}

}  // namespace gp
