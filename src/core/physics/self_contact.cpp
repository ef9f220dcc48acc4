#include "garment_prediction/core/physics/self_contact.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
/// Cell coordinates are kept in 21 bits each (cells of a few millimetres span kilometres).
constexpr std::int64_t kCellOffset = 1 << 20;
constexpr std::uint64_t kCellMask = (1u << 21) - 1;

std::uint64_t packCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  return ((static_cast<std::uint64_t>(x + kCellOffset) & kCellMask) << 42) |
         ((static_cast<std::uint64_t>(y + kCellOffset) & kCellMask) << 21) |
         (static_cast<std::uint64_t>(z + kCellOffset) & kCellMask);
}
}  // namespace

SelfContactFinder::SelfContactFinder(const MatrixX3iR& F, int num_vertices) : F_(F), num_vertices_(num_vertices) {
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= num_vertices)) {
    throw InputError("self-contact: a face indexes past the " + std::to_string(num_vertices) + " vertices");
  }
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges_.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
}

std::uint64_t SelfContactFinder::cellKey(const Eigen::Vector3d& x) const {
  return packCell(static_cast<std::int64_t>(std::floor(x.x() / cell_m_)),
                  static_cast<std::int64_t>(std::floor(x.y() / cell_m_)),
                  static_cast<std::int64_t>(std::floor(x.z() / cell_m_)));
}

void SelfContactFinder::addBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int primitive) {
  const Eigen::Array3d a = (lo / cell_m_).array().floor(), b = (hi / cell_m_).array().floor();
  for (std::int64_t x = static_cast<std::int64_t>(a.x()); x <= static_cast<std::int64_t>(b.x()); ++x) {
    for (std::int64_t y = static_cast<std::int64_t>(a.y()); y <= static_cast<std::int64_t>(b.y()); ++y) {
      for (std::int64_t z = static_cast<std::int64_t>(a.z()); z <= static_cast<std::int64_t>(b.z()); ++z) {
        cells_.emplace_back(packCell(x, y, z), primitive);
      }
    }
  }
}

void SelfContactFinder::find(const MatrixX3dR& X, double radius_m) {
  if (X.rows() != num_vertices_) {
    throw InputError("self-contact: " + std::to_string(X.rows()) + " positions for " + std::to_string(num_vertices_) +
                     " vertices");
  }
  if (!(radius_m > 0) || !std::isfinite(radius_m)) throw InputError("self-contact: the radius must be positive");
  if (!X.allFinite()) throw InputError("self-contact: a position is not finite");
  // Cells about an edge long (at least the radius twice): a vertex's box then meets a few cells, and a cell holds
  // a few primitives.
  double mean_edge = 0.0;
  for (const auto& [a, b] : edges_) mean_edge += (X.row(a) - X.row(b)).norm();
  mean_edge /= std::max<size_t>(1, edges_.size());
  cell_m_ = std::max({mean_edge, 2.0 * radius_m, 1e-6});
  findPointTriangle(X, radius_m);
  findEdgeEdge(X, radius_m);
}

void SelfContactFinder::findPointTriangle(const MatrixX3dR& X, double radius_m) {
  cells_.clear();
  for (int f = 0; f < F_.rows(); ++f) {
    const Eigen::Vector3d a = X.row(F_(f, 0)), b = X.row(F_(f, 1)), c = X.row(F_(f, 2));
    addBox(a.cwiseMin(b).cwiseMin(c).array() - radius_m, a.cwiseMax(b).cwiseMax(c).array() + radius_m, f);
  }
  std::sort(cells_.begin(), cells_.end());
  point_triangle_.clear();
  const double r2 = radius_m * radius_m;
  for (int i = 0; i < num_vertices_; ++i) {
    const Eigen::Vector3d p = X.row(i);
    const std::uint64_t key = cellKey(p);
    auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, -1));
    for (; it != cells_.end() && it->first == key; ++it) {
      const int f = it->second;
      if (F_(f, 0) == i || F_(f, 1) == i || F_(f, 2) == i) continue;
      const Eigen::Vector3d a = X.row(F_(f, 0)), b = X.row(F_(f, 1)), c = X.row(F_(f, 2));
      const Eigen::Vector3d w = closestPointBarycentric(p, a, b, c);
      const double d2 = (p - (w[0] * a + w[1] * b + w[2] * c)).squaredNorm();
      if (d2 < r2) point_triangle_.push_back({i, f, w, std::sqrt(d2)});
    }
  }
}

void SelfContactFinder::findEdgeEdge(const MatrixX3dR& X, double radius_m) {
  cells_.clear();
  for (size_t e = 0; e < edges_.size(); ++e) {
    const Eigen::Vector3d a = X.row(edges_[e][0]), b = X.row(edges_[e][1]);
    addBox(a.cwiseMin(b).array() - radius_m, a.cwiseMax(b).array() + radius_m, static_cast<int>(e));
  }
  std::sort(cells_.begin(), cells_.end());
  edge_edge_.clear();
  const double r2 = radius_m * radius_m;
  for (size_t e = 0; e < edges_.size(); ++e) {
    const auto [p0i, p1i] = edges_[e];
    const Eigen::Vector3d p0 = X.row(p0i), p1 = X.row(p1i);
    // The other edge's grown box holds every point within the radius of it, so the cells of this edge's own box
    // (not grown) meet every candidate.
    candidates_.clear();
    const Eigen::Array3d lo = (p0.cwiseMin(p1) / cell_m_).array().floor(), hi = (p0.cwiseMax(p1) / cell_m_).array().floor();
    for (std::int64_t x = static_cast<std::int64_t>(lo.x()); x <= static_cast<std::int64_t>(hi.x()); ++x) {
      for (std::int64_t y = static_cast<std::int64_t>(lo.y()); y <= static_cast<std::int64_t>(hi.y()); ++y) {
        for (std::int64_t z = static_cast<std::int64_t>(lo.z()); z <= static_cast<std::int64_t>(hi.z()); ++z) {
          const std::uint64_t key = packCell(x, y, z);
          auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, -1));
          for (; it != cells_.end() && it->first == key; ++it) {
            if (it->second > static_cast<int>(e)) candidates_.push_back(it->second);
          }
        }
      }
    }
    std::sort(candidates_.begin(), candidates_.end());
    candidates_.erase(std::unique(candidates_.begin(), candidates_.end()), candidates_.end());
    for (const int g : candidates_) {
      const auto [q0i, q1i] = edges_[g];
      if (q0i == p0i || q0i == p1i || q1i == p0i || q1i == p1i) continue;
      const Eigen::Vector3d q0 = X.row(q0i), q1 = X.row(q1i);
      const Eigen::Vector2d st = closestSegmentParameters(p0, p1, q0, q1);
      const double d2 = ((p0 + st[0] * (p1 - p0)) - (q0 + st[1] * (q1 - q0))).squaredNorm();
      if (d2 < r2) edge_edge_.push_back({static_cast<int>(e), g, st[0], st[1], std::sqrt(d2)});
    }
  }
}

}  // namespace gp
