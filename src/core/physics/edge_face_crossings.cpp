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
/// Not inlined: update() keeps the t of earlier searches, so every search must compute it with the same code.
[[gnu::noinline]] double segmentThroughTriangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                                                const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                const Eigen::Vector3d& c) {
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
  face_edges_.assign(F.rows(), {-1, -1, -1});
  for (const auto& [edge, faces] : faces_of) {
    const int e = static_cast<int>(edges_.size());
    edges_.push_back(edge);
    edge_faces_.push_back(faces);
    for (const int f : faces) {
      if (f < 0) continue;
      for (int k = 0; k < 3; ++k) {
        if (face_edges_[f][k] < 0) {
          face_edges_[f][k] = e;
          break;
        }
      }
    }
  }
}

void EdgeFaceCrossings::checkPositions(const MatrixX3dR& X) const {
  if (X.rows() != num_vertices_) {
    throw InputError("edge-face crossings: " + std::to_string(X.rows()) + " positions for " +
                     std::to_string(num_vertices_) + " vertices");
  }
  if (!X.allFinite()) throw InputError("edge-face crossings: a position is not finite");
}

template <class Visit>
void EdgeFaceCrossings::forEachBucket(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, std::uint32_t mask,
                                      const Visit& visit) const {
  auto cellOf = [&](const Eigen::Vector3d& x) {
    return Cell{static_cast<std::int64_t>(std::floor(x.x() / cell_m_)),
                static_cast<std::int64_t>(std::floor(x.y() / cell_m_)),
                static_cast<std::int64_t>(std::floor(x.z() / cell_m_))};
  };
  const Cell l = cellOf(lo), h = cellOf(hi);
  const std::int64_t cells = (h[0] - l[0] + 1) * (h[1] - l[1] + 1) * (h[2] - l[2] + 1);
  if (cells > kMaxCellsPerBox) {
    throw InputError("edge-face crossings: a box spans " + std::to_string(cells) +
                     " cells (the cloth has blown apart)");
  }
  for (std::int64_t x = l[0]; x <= h[0]; ++x) {
    for (std::int64_t y = l[1]; y <= h[1]; ++y) {
      for (std::int64_t z = l[2]; z <= h[2]; ++z) visit(cellBucket(Cell{x, y, z}, mask));
    }
  }
}

std::uint32_t EdgeFaceCrossings::fillGrid(const MatrixX3dR& X) {
  const int num_faces = static_cast<int>(F_.rows());
  double mean_edge = 0.0;
  for (const auto& [a, b] : edges_) mean_edge += (X.row(a) - X.row(b)).norm();
  cell_m_ = std::max(2.0 * mean_edge / static_cast<double>(edges_.size()), 1e-6);
  face_lo_.resize(num_faces, 3);
  face_hi_.resize(num_faces, 3);
  for (int f = 0; f < num_faces; ++f) {
    const Eigen::Vector3d a = X.row(F_(f, 0)), b = X.row(F_(f, 1)), c = X.row(F_(f, 2));
    face_lo_.row(f) = a.cwiseMin(b).cwiseMin(c).transpose();
    face_hi_.row(f) = a.cwiseMax(b).cwiseMax(c).transpose();
  }
  std::uint32_t mask = 1;
  while (mask < 8u * static_cast<std::uint32_t>(num_faces)) mask <<= 1;
  --mask;
  // Faces into the buckets of their cells (CSR), counted first.
  bucket_begin_.assign(mask + 2, 0);
  for (int f = 0; f < num_faces; ++f) {
    forEachBucket(face_lo_.row(f), face_hi_.row(f), mask, [&](std::uint32_t k) { ++bucket_begin_[k + 1]; });
  }
  for (std::uint32_t k = 0; k <= mask; ++k) bucket_begin_[k + 1] += bucket_begin_[k];
  bucket_items_.resize(bucket_begin_[mask + 1]);
  fill_.assign(bucket_begin_.begin(), bucket_begin_.end() - 1);
  for (int f = 0; f < num_faces; ++f) {
    forEachBucket(face_lo_.row(f), face_hi_.row(f), mask, [&](std::uint32_t k) { bucket_items_[fill_[k]++] = f; });
  }
  return mask;
}

template <class Accept>
void EdgeFaceCrossings::crossEdge(const MatrixX3dR& X, int e, std::uint32_t mask, const Accept& accept,
                                  std::vector<EdgeFaceCrossing>& out) const {
  const auto [i, j] = edges_[e];
  const Eigen::Vector3d p0 = X.row(i), p1 = X.row(j);
  const Eigen::Vector3d elo = p0.cwiseMin(p1), ehi = p0.cwiseMax(p1);
  const size_t first = out.size();
  forEachBucket(elo, ehi, mask, [&](std::uint32_t k) {
    for (int n = bucket_begin_[k]; n < bucket_begin_[k + 1]; ++n) {
      const int f = bucket_items_[n];
      if ((elo.array() > face_hi_.row(f).transpose().array()).any() ||
          (face_lo_.row(f).transpose().array() > ehi.array()).any()) {
        continue;
      }
      if ((F_.row(f).array() == i).any() || (F_.row(f).array() == j).any() || !accept(f)) continue;
      const double t = segmentThroughTriangle(p0, p1, X.row(F_(f, 0)), X.row(F_(f, 1)), X.row(F_(f, 2)));
      if (t >= 0.0) out.push_back({e, f, t});
    }
  });
  // A face in several of the edge's cells is found once per cell.
  std::sort(out.begin() + first, out.end(),
            [](const EdgeFaceCrossing& l, const EdgeFaceCrossing& r) { return l.face < r.face; });
  out.erase(std::unique(out.begin() + first, out.end(),
                        [](const EdgeFaceCrossing& l, const EdgeFaceCrossing& r) { return l.face == r.face; }),
            out.end());
}

const std::vector<EdgeFaceCrossing>& EdgeFaceCrossings::find(const MatrixX3dR& X, int threads) {
  searched_ = false;  // until this search is whole: update() builds on it
  checkPositions(X);
  crossings_.clear();
  if (F_.rows() > 0) {
    const std::uint32_t mask = fillGrid(X);
    // Runs of edges, each into its own list, joined in order: the serial search's order on any number of threads.
    constexpr int kRun = 512;
    const int num_edges = static_cast<int>(edges_.size());
    const int runs = (num_edges + kRun - 1) / kRun;
    chunk_crossings_.resize(runs);
#pragma omp parallel for schedule(dynamic, 1) num_threads(std::max(1, threads))
    for (int r = 0; r < runs; ++r) {
      chunk_crossings_[r].clear();
      for (int e = r * kRun; e < std::min(num_edges, (r + 1) * kRun); ++e) {
        crossEdge(X, e, mask, [](int) { return true; }, chunk_crossings_[r]);
      }
    }
    for (const std::vector<EdgeFaceCrossing>& run : chunk_crossings_) {
      crossings_.insert(crossings_.end(), run.begin(), run.end());
    }
  }
  searched_ = true;
  return crossings_;
}

const std::vector<EdgeFaceCrossing>& EdgeFaceCrossings::update(const MatrixX3dR& X, const std::vector<char>& moved) {
  if (moved.size() != static_cast<size_t>(num_vertices_)) {
    throw InputError("edge-face crossings: " + std::to_string(moved.size()) + " moved flags for " +
                     std::to_string(num_vertices_) + " vertices");
  }
  if (!searched_) return find(X);
  searched_ = false;
  checkPositions(X);
  auto movedEdge = [&](int e) { return moved[edges_[e][0]] || moved[edges_[e][1]]; };
  auto movedFace = [&](int f) { return moved[F_(f, 0)] || moved[F_(f, 1)] || moved[F_(f, 2)]; };
  previous_.swap(crossings_);
  crossings_.clear();
  if (F_.rows() == 0) {
    searched_ = true;
    return crossings_;
  }
  const std::uint32_t mask = fillGrid(X);
  for (const EdgeFaceCrossing& c : previous_) {
    if (!movedEdge(c.edge) && !movedFace(c.face)) crossings_.push_back(c);
  }
  const int num_edges = static_cast<int>(edges_.size());
  for (int e = 0; e < num_edges; ++e) {
    if (movedEdge(e)) crossEdge(X, e, mask, [](int) { return true; }, crossings_);
  }
  // An unmoved edge through a moved face lies in one of its own faces' boxes, which meets the moved face's box.
  near_moved_.assign(num_edges, 0);
  for (int f = 0; f < static_cast<int>(F_.rows()); ++f) {
    if (!movedFace(f)) continue;
    forEachBucket(face_lo_.row(f), face_hi_.row(f), mask, [&](std::uint32_t k) {
      for (int n = bucket_begin_[k]; n < bucket_begin_[k + 1]; ++n) {
        const int g = bucket_items_[n];
        if ((face_lo_.row(g).array() > face_hi_.row(f).array()).any() ||
            (face_lo_.row(f).array() > face_hi_.row(g).array()).any()) {
          continue;
        }
        for (const int e : face_edges_[g]) {
          if (e >= 0 && !movedEdge(e)) near_moved_[e] = 1;
        }
      }
    });
  }
  for (int e = 0; e < num_edges; ++e) {
    if (near_moved_[e]) crossEdge(X, e, mask, movedFace, crossings_);
  }
  std::sort(crossings_.begin(), crossings_.end(), [](const EdgeFaceCrossing& l, const EdgeFaceCrossing& r) {
    return l.edge != r.edge ? l.edge < r.edge : l.face < r.face;
  });
  searched_ = true;
  return crossings_;
}

}  // namespace gp
