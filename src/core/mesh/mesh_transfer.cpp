#include "garment_prediction/core/mesh/mesh_transfer.h"

#include <cmath>
#include <iterator>
#include <limits>

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

void MeshTransfer::addRow(const std::vector<std::pair<int, double>>& entries) {
  for (const auto& [i, w] : entries) {
    index.push_back(i);
    weight.push_back(w);
  }
  row_start.push_back(static_cast<int>(index.size()));
}

Eigen::VectorXd MeshTransfer::sourceShares() const {
  Eigen::VectorXd share = Eigen::VectorXd::Zero(num_sources);
  for (size_t k = 0; k < index.size(); ++k) share[index[k]] += weight[k];
  return share;
}

void MeshTransfer::checkSources(long source_rows) const {
  if (source_rows != num_sources) {
    throw InputError("mesh transfer: the input has " + std::to_string(source_rows) + " rows, the map reads " +
                     std::to_string(num_sources));
  }
}

void validateTransfer(const MeshTransfer& transfer, int expected_rows, const std::string& what) {
  if (transfer.rows() != expected_rows) {
    throw InputError(what + ": " + std::to_string(transfer.rows()) + " rows, expected " + std::to_string(expected_rows));
  }
  if (transfer.row_start.front() != 0 || transfer.row_start.back() != static_cast<int>(transfer.index.size()) ||
      transfer.index.size() != transfer.weight.size()) {
    throw InputError(what + ": row offsets do not match the " + std::to_string(transfer.index.size()) + " entries");
  }
  for (int i = 0; i < transfer.rows(); ++i) {
    if (transfer.row_start[i + 1] <= transfer.row_start[i]) throw InputError(what + ": row " + std::to_string(i) + " is empty");
    double sum = 0.0;
    for (int k = transfer.row_start[i]; k < transfer.row_start[i + 1]; ++k) {
      if (transfer.index[k] < 0 || transfer.index[k] >= transfer.num_sources) {
        throw InputError(what + ": row " + std::to_string(i) + " reads vertex " + std::to_string(transfer.index[k]) +
                         " outside [0, " + std::to_string(transfer.num_sources) + ")");
      }
      if (!std::isfinite(transfer.weight[k])) throw InputError(what + ": row " + std::to_string(i) + " has a non-finite weight");
      sum += transfer.weight[k];
    }
    if (std::abs(sum - 1.0) > 1e-9) {
      throw InputError(what + ": the weights of row " + std::to_string(i) + " sum to " + std::to_string(sum) + ", not 1");
    }
  }
}

MeshTransfer closestPointTransfer(const TriangleMesh& mesh, const MatrixX3dR& P, const MatrixX3dR& N,
                                  double search_m) {
  if (N.rows() != 0 && N.rows() != P.rows()) {
    throw InputError("closest-point transfer: " + std::to_string(N.rows()) + " normals for " + std::to_string(P.rows()) +
                     " points");
  }
  using K = CGAL::Simple_cartesian<double>;
  using Triangles = std::vector<K::Triangle_3>;
  using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
  const auto point = [](const Eigen::Vector3d& p) { return K::Point_3(p.x(), p.y(), p.z()); };
  Triangles triangles;
  triangles.reserve(mesh.F.rows());
  for (int f = 0; f < mesh.F.rows(); ++f) {
    triangles.emplace_back(point(mesh.V.row(mesh.F(f, 0))), point(mesh.V.row(mesh.F(f, 1))),
                           point(mesh.V.row(mesh.F(f, 2))));
  }
  Tree tree(triangles.cbegin(), triangles.cend());
  tree.accelerate_distance_queries();
  const auto faceNormal = [&](int f) { return triangles[f].supporting_plane().orthogonal_vector(); };
  const auto closestOn = [&](int f, const Eigen::Vector3d& p) {
    return closestPointBarycentric(p, mesh.V.row(mesh.F(f, 0)), mesh.V.row(mesh.F(f, 1)), mesh.V.row(mesh.F(f, 2)));
  };
  MeshTransfer transfer;
  transfer.num_sources = static_cast<int>(mesh.V.rows());
  std::vector<Triangles::const_iterator> near;
  for (int i = 0; i < P.rows(); ++i) {
    const Eigen::Vector3d p = P.row(i);
    const auto hit = tree.closest_point_and_primitive(point(p));
    int f = static_cast<int>(hit.second - triangles.cbegin());
    if (N.rows() != 0 && faceNormal(f) * K::Vector_3(N(i, 0), N(i, 1), N(i, 2)) < 0.0) {
      // The closest face faces the other way: look for one on the point's own side within the search radius.
      const double r = std::sqrt(CGAL::squared_distance(point(p), hit.first)) + search_m;
      near.clear();
      tree.all_intersected_primitives(CGAL::Bbox_3(p.x() - r, p.y() - r, p.z() - r, p.x() + r, p.y() + r, p.z() + r),
                                      std::back_inserter(near));
      double best = std::numeric_limits<double>::infinity();
      for (const auto it : near) {
        const int g = static_cast<int>(it - triangles.cbegin());
        if (faceNormal(g) * K::Vector_3(N(i, 0), N(i, 1), N(i, 2)) < 0.0) continue;
        const Eigen::Vector3d w = closestOn(g, p);
        const double d = (p - (w[0] * mesh.V.row(mesh.F(g, 0)) + w[1] * mesh.V.row(mesh.F(g, 1)) +
                               w[2] * mesh.V.row(mesh.F(g, 2))).transpose()).squaredNorm();
        if (d < best) best = d, f = g;
      }
    }
    const Eigen::Vector3d w = closestOn(f, p);
    transfer.addRow({{mesh.F(f, 0), w[0]}, {mesh.F(f, 1), w[1]}, {mesh.F(f, 2), w[2]}});
  }
  return transfer;
}

}  // namespace gp
