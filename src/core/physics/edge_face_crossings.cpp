#include "garment_prediction/core/physics/edge_face_crossings.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <string>

#include "garment_prediction/core/util/error.h"
#include "spatial_hash.h"

namespace gp {

namespace {

constexpr std::int64_t kMaxCellsPerBox = 4096;

using Cell = GridCell;

/// The segment p0-p1 through the triangle abc (its interior or rim): t along the segment, or a negative value.
double segmentThroughTriangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = p1 - p0, e1 = b - a, e2 = c - a;
  const Eigen::Vector3d q = d.cross(e2);
  const double det = e1.dot(q);
  if (std::abs(det) < 1e-18) return -1.0;  // parallel (coplanar layers touch, they do not pierce)
  const Eigen::Vector3d s = p0 - a;
  const double u = s.dot(q) / det;
  if (u < 0.0 || u > 1.0) return -1.0;
  const Eigen::Vector3d r = s.cross(e1);
  const double v = d.dot(r) / det;
  if (v < 0.0 || u + v > 1.0) return -1.0;
  const double t = e2.dot(r) / det;
  return t >= 0.0 && t <= 1.0 ? t : -1.0;
}

}  // namespace

EdgeFaceCrossings::EdgeFaceCrossings(const MatrixX3iR& F, int num_vertices) : F_(F), num_vertices_(num_vertices) {
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= num_vertices)) {
    throw InputError("edge-face crossings: a face indexes past the " + std::to_string(num_vertices) + " vertices");
  }
  std::map<std::array<int, 2>, std::array<int, 2>> faces_of;
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      auto [it, added] = faces_of.try_emplace({std::min(a, b), std::max(a, b)}, std::array<int, 2>{f, -1});
      if (!added && it->second[1] < 0) it->second[1] = f;
    }
  }
  for (const auto& [edge, faces] : faces_of) {
    edges_.push_back(edge);
    edge_faces_.push_back(faces);
  }
}

const std::vector<EdgeFaceCrossing>& EdgeFaceCrossings::find(const MatrixX3dR& X) {
  if (X.rows() != num_vertices_) {
    throw InputError("edge-face crossings: " + std::to_string(X.rows()) + " positions for " +
                     std::to_string(num_vertices_) + " vertices");
  }
  if (!X.allFinite()) throw InputError("edge-face crossings: a position is not finite");
  crossings_.clear();
  const int num_faces = static_cast<int>(F_.rows());
  if (num_faces == 0) return crossings_;
  double mean_edge = 0.0;
  for (const auto& [a, b] : edges_) mean_edge += (X.row(a) - X.row(b)).norm();
  const double cell_m = std::max(2.0 * mean_edge / static_cast<double>(edges_.size()), 1e-6);
  auto cellOf = [&](const Eigen::Vector3d& x) {
    return Cell{static_cast<std::int64_t>(std::floor(x.x() / cell_m)),
                static_cast<std::int64_t>(std::floor(x.y() / cell_m)),
                static_cast<std::int64_t>(std::floor(x.z() / cell_m))};
  };
  auto forEachCell = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const auto& visit) {
    const Cell l = cellOf(lo), h = cellOf(hi);
    const std::int64_t cells = (h[0] - l[0] + 1) * (h[1] - l[1] + 1) * (h[2] - l[2] + 1);
    if (cells > kMaxCellsPerBox) {
      throw InputError("edge-face crossings: a box spans " + std::to_string(cells) + " cells (the cloth has blown apart)");
    }
    for (std::int64_t x = l[0]; x <= h[0]; ++x) {
      for (std::int64_t y = l[1]; y <= h[1]; ++y) {
        for (std::int64_t z = l[2]; z <= h[2]; ++z) visit(Cell{x, y, z});
      }
    }
  };
  MatrixX3dR& lo = face_lo_;
  MatrixX3dR& hi = face_hi_;
  lo.resize(num_faces, 3);
  hi.resize(num_faces, 3);
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3d a = X.row(F_(f, 0)), b = X.row(F_(f, 1)), c = X.row(F_(f, 2));
    lo.row(f) = a.cwiseMin(b).cwiseMin(c).transpose();
    hi.row(f) = a.cwiseMax(b).cwiseMax(c).transpose();
  }
  std::uint32_t mask = 1;
  while (mask < 8u * static_cast<std::uint32_t>(num_faces)) mask <<= 1;
  --mask;
  // Faces into the buckets of their cells (CSR), counted first.
  bucket_begin_.assign(mask + 2, 0);
  for (int f = 0; f < num_faces; ++f) {
    forEachCell(lo.row(f), hi.row(f), [&](const Cell& c) { ++bucket_begin_[cellBucket(c, mask) + 1]; });
  }
  for (std::uint32_t k = 0; k <= mask; ++k) bucket_begin_[k + 1] += bucket_begin_[k];
  bucket_items_.resize(bucket_begin_[mask + 1]);
  fill_.assign(bucket_begin_.begin(), bucket_begin_.end() - 1);
  for (int f = 0; f < num_faces; ++f) {
    forEachCell(lo.row(f), hi.row(f), [&](const Cell& c) { bucket_items_[fill_[cellBucket(c, mask)]++] = f; });
  }
  for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
    const auto [i, j] = edges_[e];
    const Eigen::Vector3d p0 = X.row(i), p1 = X.row(j);
    const Eigen::Vector3d elo = p0.cwiseMin(p1), ehi = p0.cwiseMax(p1);
    const size_t first = crossings_.size();
    forEachCell(elo, ehi, [&](const Cell& c) {
      const std::uint32_t k = cellBucket(c, mask);
      for (int n = bucket_begin_[k]; n < bucket_begin_[k + 1]; ++n) {
        const int f = bucket_items_[n];
        if ((elo.array() > hi.row(f).transpose().array()).any() || (lo.row(f).transpose().array() > ehi.array()).any()) {
          continue;
        }
        if ((F_.row(f).array() == i).any() || (F_.row(f).array() == j).any()) continue;
        const double t = segmentThroughTriangle(p0, p1, X.row(F_(f, 0)), X.row(F_(f, 1)), X.row(F_(f, 2)));
        if (t >= 0.0) crossings_.push_back({e, f, t});
      }
    });
    // A face in several of the edge's cells is found once per cell.
    std::sort(crossings_.begin() + first, crossings_.end(),
              [](const EdgeFaceCrossing& l, const EdgeFaceCrossing& r) { return l.face < r.face; });
    crossings_.erase(std::unique(crossings_.begin() + first, crossings_.end(),
                                 [](const EdgeFaceCrossing& l, const EdgeFaceCrossing& r) { return l.face == r.face; }),
                     crossings_.end());
  }
  return crossings_;
}

}  // namespace gp
