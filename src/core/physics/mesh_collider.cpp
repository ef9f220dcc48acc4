#include "garment_prediction/core/physics/mesh_collider.h"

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
}

MeshBodyCollider::~MeshBodyCollider() = default;

void MeshBodyCollider::setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) {
  prev_V_.swap(V_);
  skinLinearBlend(rest_.V, weights_, skinning, V_);
}

void MeshBodyCollider::selectCandidates(const MatrixX3dR& X, double radius_m, int /*threads*/) {
  const MatrixX3iR& F = rest_.F;
  for (int f = 0; f < F.rows(); ++f) {
    tree_->triangles[f] = K::Triangle_3(point(V_.row(F(f, 0))), point(V_.row(F(f, 1))), point(V_.row(F(f, 2))));
  }
  tree_->tree.rebuild(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.accelerate_distance_queries();
  face_.resize(X.rows());
  const double r2 = radius_m * radius_m;
  for (int i = 0; i < X.rows(); ++i) {
    const K::Point_3 q = point(X.row(i).transpose());
    const auto hit = tree_->tree.closest_point_and_primitive(q);
    face_[i] = CGAL::squared_distance(q, hit.first) <= r2 ? static_cast<int>(hit.second - tree_->triangles.cbegin()) : -1;
  }
}

bool MeshBodyCollider::query(int i, const Eigen::Vector3d& x, BodyContact& contact) const {
  if (i >= face_.rows() || face_[i] < 0) return false;
  const int f = face_[i];
  const Eigen::Vector3d a = V_.row(rest_.F(f, 0)), b = V_.row(rest_.F(f, 1)), c = V_.row(rest_.F(f, 2));
  const Eigen::Vector3d bc = closestPointBarycentric(x, a, b, c);
  const Eigen::Vector3d p = bc[0] * a + bc[1] * b + bc[2] * c;
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d r = x - p;
  const double len = r.norm();
  const double side = r.dot(n) >= 0 ? 1.0 : -1.0;
  contact.pinched = false;
  contact.distance_m = side * len;
  contact.normal = len > 1e-9 ? Eigen::Vector3d(side * r / len) : n;
  const Eigen::Vector3d p_prev = (bc[0] * prev_V_.row(rest_.F(f, 0)) + bc[1] * prev_V_.row(rest_.F(f, 1)) +
                                  bc[2] * prev_V_.row(rest_.F(f, 2))).transpose();
  contact.surface_motion_m = p - p_prev;
  return true;
}

}  // namespace gp
