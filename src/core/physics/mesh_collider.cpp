#include "garment_prediction/core/physics/mesh_collider.h"

#include <cmath>
#include <vector>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

K::Point_3 point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

/// Unit normal of triangle abc, zero when it has no area.
Eigen::Vector3d unitNormal(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 1e-14 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

/// Angle at corner a of triangle abc, zero when an edge there has no length.
double cornerAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d u = b - a, v = c - a;
  const double s = u.cross(v).norm(), d = u.dot(v);
  return s > 0.0 || d != 0.0 ? std::atan2(s, d) : 0.0;
}

}  // namespace

struct MeshBodyCollider::Tree {
  Triangles triangles;
  AabbTree tree;
};

MeshBodyCollider::MeshBodyCollider(const TriangleMesh& rest, SparseWeights weights)
    : rest_(rest), weights_(std::move(weights)), tree_(std::make_unique<Tree>()) {
  validateMesh(rest_, "body collision mesh");
  if (weights_.rows() != rest_.V.rows()) {
    throw InputError("body collision mesh: " + std::to_string(weights_.rows()) + " weight rows for " +
                     std::to_string(rest_.V.rows()) + " vertices");
  }
  V_ = rest_.V;
  prev_V_ = V_;
  tree_->triangles.resize(rest_.F.rows());
  // Faces around each vertex and the face across each edge, for the pseudo-normals.
  topology_ = buildTopology(rest_.F, static_cast<int>(rest_.V.rows()));
}

int MeshBodyCollider::across(int f, int k) const {
  const int e = topology_.face_edges(f, k);
  return topology_.edge_faces(e, 0) == f ? topology_.edge_faces(e, 1) : topology_.edge_faces(e, 0);
}

Eigen::Vector3d MeshBodyCollider::faceNormal(int f) const {
  return unitNormal(V_.row(rest_.F(f, 0)), V_.row(rest_.F(f, 1)), V_.row(rest_.F(f, 2)));
}

Eigen::Vector3d MeshBodyCollider::vertexPseudoNormal(int v) const {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int q = topology_.vertex_face_start[v]; q < topology_.vertex_face_start[v + 1]; ++q) {
    const int f = topology_.vertex_faces[q];
    int k = 0;
    while (rest_.F(f, k) != v) ++k;
    const Eigen::Vector3d a = V_.row(v), b = V_.row(rest_.F(f, (k + 1) % 3)), c = V_.row(rest_.F(f, (k + 2) % 3));
    n += cornerAngle(a, b, c) * unitNormal(a, b, c);
  }
  return n;
}

Eigen::Vector3d MeshBodyCollider::pseudoNormal(int f, const Eigen::Vector3d& bc) const {
  // Baerentzen and Aanaes (2005): the sign of (x - p) . n is exact on a closed mesh when n is the pseudo-normal of
  // the feature p lies on: the face's normal inside it, the sum of both faces' normals on an edge, the
  // angle-weighted sum of the faces' normals at a corner. A face collapsed to a line or point has no normal and
  // gives its edges' or corners'.
  const int zeros = (bc[0] == 0.0) + (bc[1] == 0.0) + (bc[2] == 0.0);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  if (zeros == 0) n = faceNormal(f);
  if (zeros == 1 || (zeros == 0 && n.isZero())) {
    for (int k = 0; k < 3; ++k) {
      if (zeros == 1 && bc[(k + 2) % 3] != 0.0) continue;  // edge k runs from corner k to corner k + 1
      n += faceNormal(f);
      if (across(f, k) >= 0) n += faceNormal(across(f, k));
      if (zeros == 1) break;
    }
  }
  if (zeros == 2 || n.squaredNorm() < 1e-20) {
    n.setZero();
    for (int k = 0; k < 3; ++k) {
      if (bc[k] != 0.0 || zeros < 2) n += vertexPseudoNormal(rest_.F(f, k));
    }
  }
  return n;
}

MeshBodyCollider::~MeshBodyCollider() = default;

void MeshBodyCollider::setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) {
  prev_V_.swap(V_);
  skinLinearBlend(rest_.V, weights_, skinning, V_);
}

void MeshBodyCollider::selectCandidates(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, int threads,
                                        const std::array<Eigen::Isometry3d, kNumJoints>* /*until*/) {
  const MatrixX3iR& F = rest_.F;
  for (int f = 0; f < F.rows(); ++f) {
    tree_->triangles[f] = K::Triangle_3(point(V_.row(F(f, 0))), point(V_.row(F(f, 1))), point(V_.row(F(f, 2))));
  }
  tree_->tree.rebuild(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.accelerate_distance_queries();
  if (face_.rows() < X.rows()) face_.resize(X.rows());
  selected_ = static_cast<int>(X.rows());
  const double r2 = radius_m * radius_m;
  // CGAL's tree answers const queries from any thread once accelerate_distance_queries has built its search tree.
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int i = 0; i < X.rows(); ++i) {
    const K::Point_3 q = point(X.row(i).transpose());
    const auto hit = tree_->tree.closest_point_and_primitive(q);
    face_[i] = CGAL::squared_distance(q, hit.first) <= r2 ? static_cast<int>(hit.second - tree_->triangles.cbegin()) : -1;
  }
}

bool MeshBodyCollider::query(int i, const Eigen::Vector3d& x, BodyContact& contact) const {
  if (i >= selected_ || face_[i] < 0) return false;
  const int f = face_[i];
  const Eigen::Vector3d a = V_.row(rest_.F(f, 0)), b = V_.row(rest_.F(f, 1)), c = V_.row(rest_.F(f, 2));
  const Eigen::Vector3d bc = closestPointBarycentric(x, a, b, c);
  const Eigen::Vector3d p = bc[0] * a + bc[1] * b + bc[2] * c;
  const Eigen::Vector3d n = pseudoNormal(f, bc);
  const double n_len = n.norm();
  if (!(n_len > 1e-10)) return false;  // the whole neighbourhood collapsed: no direction to push along
  const Eigen::Vector3d r = x - p;
  const double len = r.norm();
  const double side = r.dot(n) >= 0 ? 1.0 : -1.0;
  contact.pinched = false;
  contact.distance_m = side * len;
  contact.normal = len > 1e-9 ? Eigen::Vector3d(side * r / len) : Eigen::Vector3d(n / n_len);
  const Eigen::Vector3d p_prev = (bc[0] * prev_V_.row(rest_.F(f, 0)) + bc[1] * prev_V_.row(rest_.F(f, 1)) +
                                  bc[2] * prev_V_.row(rest_.F(f, 2))).transpose();
  contact.surface_motion_m = p - p_prev;
  return true;
}

}  // namespace gp
