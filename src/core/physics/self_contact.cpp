#include "garment_prediction/core/physics/self_contact.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/util/error.h"
#include "spatial_hash.h"

namespace gp {

namespace {

/// A primitive's box over more cells than this is a cloth blown apart, not contact: refused, not searched.
constexpr std::int64_t kMaxCellsPerBox = 4096;

std::uint32_t maskFor(size_t items) {
  std::uint32_t n = 1;
  while (n < 2 * items) n <<= 1;
  return n - 1;
}

using Cell = std::array<std::int64_t, 3>;

/// f(cell) for every cell from lo to hi (inclusive), x outermost.
template <class F>
void forEachCell(const Cell& lo, const Cell& hi, const F& f) {
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) f(Cell{x, y, z});
    }
  }
}

std::int64_t cellCount(const Cell& lo, const Cell& hi) {
  return (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
}

/// (std::array's == compares through memcmp, a call per candidate in the inner loops.)
bool sameCell(const Cell& a, const Cell& b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

bool boxesOverlap(const Eigen::Vector3d& lo_a, const Eigen::Vector3d& hi_a, const Eigen::Vector3d& lo_b,
                  const Eigen::Vector3d& hi_b) {
  return (lo_a.array() <= hi_b.array()).all() && (lo_b.array() <= hi_a.array()).all();
}

/// body(k, out) for every k in [0, n) on `threads` threads, each appending to its own list; the lists joined and
/// sorted by `less` (a total order), so the result does not depend on the threads.
template <class T, class Body, class Less>
void collectSorted(int n, int threads, const Body& body, const Less& less, std::vector<T>& out) {
  std::vector<std::vector<T>> parts(threads);
#pragma omp parallel num_threads(threads)
  {
    std::vector<T>& mine = parts[omp_get_thread_num()];
#pragma omp for schedule(dynamic, 256)
    for (int k = 0; k < n; ++k) body(k, mine);
  }
  out.clear();
  for (const std::vector<T>& part : parts) out.insert(out.end(), part.begin(), part.end());
  std::sort(out.begin(), out.end(), less);
}

/// A float at most `x` (at least, for floatAbove) less a margin that covers rounding any double near x to float:
/// a box test in float with these bounds passes every point the same test in double passes.
float floatBelow(double x) { return static_cast<float>(x - 1e-6 * (1.0 + std::abs(x))); }
float floatAbove(double x) { return static_cast<float>(x + 1e-6 * (1.0 + std::abs(x))); }

/// The float copies of a bucket run's boxes, a query's bounds and the test between them (the prefilter).
struct FloatBox {
  float lo[3], hi[3];
  FloatBox(const Eigen::Vector3d& l, const Eigen::Vector3d& h)
      : lo{floatBelow(l.x()), floatBelow(l.y()), floatBelow(l.z())},
        hi{floatAbove(h.x()), floatAbove(h.y()), floatAbove(h.z())} {}
};

/// keep(j) for each j in [begin, end), in order, for which passes(j) holds. passes is evaluated on blocks without a
/// branch (its result only advances the block's count): the prefilter passes about a third of the candidates, a
/// branch on it was mispredicted about as often.
template <class Passes, class Keep>
void forEachPassing(int begin, int end, const Passes& passes, const Keep& keep) {
  constexpr int kBlock = 64;
  unsigned char passed[kBlock];
  for (int j0 = begin; j0 < end; j0 += kBlock) {
    const int n = std::min(kBlock, end - j0);
    int count = 0;
    for (int t = 0; t < n; ++t) {
      passed[count] = static_cast<unsigned char>(t);
      count += passes(j0 + t);
    }
    for (int t = 0; t < count; ++t) keep(j0 + passed[t]);
  }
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
  vertex_cell_.resize(num_vertices);
  edge_lo_.resize(edges_.size(), 3);
  edge_hi_.resize(edges_.size(), 3);
  edge_cell_.resize(edges_.size());
}

SelfContactFinder::Cell SelfContactFinder::cellOf(const Eigen::Vector3d& x) const {
  return {static_cast<std::int64_t>(std::floor(x.x() / cell_m_)), static_cast<std::int64_t>(std::floor(x.y() / cell_m_)),
          static_cast<std::int64_t>(std::floor(x.z() / cell_m_))};
}

std::uint32_t SelfContactFinder::bucketOf(const Cell& c) const { return cellBucket(c, bucket_mask_); }

void SelfContactFinder::find(const MatrixX3dR& X, double radius_m, int threads) {
  find(X, radius_m, radius_m, threads);
}

void SelfContactFinder::find(const MatrixX3dR& X, double point_triangle_m, double edge_edge_m, int threads) {
  if (X.rows() != num_vertices_) {
    throw InputError("self-contact: " + std::to_string(X.rows()) + " positions for " + std::to_string(num_vertices_) +
                     " vertices");
  }
  for (const double r : {point_triangle_m, edge_edge_m}) {
    if (!(r > 0) || !std::isfinite(r)) throw InputError("self-contact: the radii must be positive");
  }
  if (!X.allFinite()) throw InputError("self-contact: a position is not finite");
  // Cells an edge and the radius twice wide: a primitive's grown box then meets at most two cells along each axis.
  double mean_edge = 0.0;
  for (const auto& [a, b] : edges_) mean_edge += (X.row(a) - X.row(b)).norm();
  mean_edge /= std::max<size_t>(1, edges_.size());
  threads = std::max(1, threads);
  cell_m_ = std::max(mean_edge + 2.0 * point_triangle_m, 1e-6);
  findPointTriangle(X, point_triangle_m, threads);
  cell_m_ = std::max(mean_edge + 2.0 * edge_edge_m, 1e-6);
  findEdgeEdge(X, edge_edge_m, threads);
}

void SelfContactFinder::checkSpan(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const char* what) const {
  const std::int64_t cells = cellCount(cellOf(lo), cellOf(hi));
  if (cells > kMaxCellsPerBox) {
    throw InputError(std::string("self-contact: ") + what + " spans " + std::to_string(cells) + " cells of " +
                     std::to_string(cell_m_) + " m (the cloth has blown apart)");
  }
}

void SelfContactFinder::findPointTriangle(const MatrixX3dR& X, double radius_m, int threads) {
  // Vertices in the buckets of their cells; each face visits the cells of its box grown by the radius.
  for (int f = 0; f < F_.rows(); ++f) {
    const Eigen::Vector3d a = X.row(F_(f, 0)), b = X.row(F_(f, 1)), c = X.row(F_(f, 2));
    checkSpan(a.cwiseMin(b).cwiseMin(c).array() - radius_m, a.cwiseMax(b).cwiseMax(c).array() + radius_m, "a triangle");
  }
  bucket_mask_ = maskFor(num_vertices_);
  bucket_begin_.assign(bucket_mask_ + 2, 0);
  bucket_items_.resize(num_vertices_);
  entries_.resize(num_vertices_);  // each vertex's bucket
  for (int v = 0; v < num_vertices_; ++v) {
    vertex_cell_[v] = cellOf(X.row(v));
    entries_[v] = bucketOf(vertex_cell_[v]);
    ++bucket_begin_[entries_[v] + 1];
  }
  for (std::uint32_t b = 0; b <= bucket_mask_; ++b) bucket_begin_[b + 1] += bucket_begin_[b];
  fill_.assign(bucket_begin_.begin(), bucket_begin_.end() - 1);
  for (int v = 0; v < num_vertices_; ++v) bucket_items_[fill_[entries_[v]]++] = v;
  // Each bucket's vertices with their positions and cells, in one run: the search reads them in order.
  bucket_vertices_.resize(num_vertices_);
  for (int d = 0; d < 3; ++d) packed_[d].resize(num_vertices_);
  for (int j = 0; j < num_vertices_; ++j) {
    const int v = bucket_items_[j];
    bucket_vertices_[j] = {X(v, 0), X(v, 1), X(v, 2), v, vertex_cell_[v]};
    for (int d = 0; d < 3; ++d) packed_[d][j] = static_cast<float>(X(v, d));
  }
  const double r2 = radius_m * radius_m;
  const auto visit = [&](int f, std::vector<PointTriangleContact>& out) {
    const int ia = F_(f, 0), ib = F_(f, 1), ic = F_(f, 2);
    const Eigen::Vector3d a = X.row(ia), b = X.row(ib), c = X.row(ic);
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c).array() - radius_m;
    const Eigen::Vector3d hi = a.cwiseMax(b).cwiseMax(c).array() + radius_m;
    const FloatBox box(lo, hi);
    const float *px = packed_[0].data(), *py = packed_[1].data(), *pz = packed_[2].data();
    const auto passes = [&](int j) {
      return (px[j] >= box.lo[0]) & (px[j] <= box.hi[0]) & (py[j] >= box.lo[1]) & (py[j] <= box.hi[1]) &
             (pz[j] >= box.lo[2]) & (pz[j] <= box.hi[2]);
    };
    forEachCell(cellOf(lo), cellOf(hi), [&](const Cell& cell) {
      const std::uint32_t k = bucketOf(cell);
      forEachPassing(bucket_begin_[k], bucket_begin_[k + 1], passes, [&](int j) {
        const BucketVertex& item = bucket_vertices_[j];
        if (item.x < lo.x() || item.x > hi.x() || item.y < lo.y() || item.y > hi.y() || item.z < lo.z() ||
            item.z > hi.z()) {
          return;
        }
        if (!sameCell(item.cell, cell)) return;  // another cell of the same bucket
        const int i = item.index;
        const Eigen::Vector3d p(item.x, item.y, item.z);
        if (i == ia || i == ib || i == ic) return;
        const Eigen::Vector3d w = closestPointBarycentric(p, a, b, c);
        const double d2 = (p - (w[0] * a + w[1] * b + w[2] * c)).squaredNorm();
        if (d2 < r2) out.push_back({i, f, w, std::sqrt(d2)});
      });
    });
  };
  collectSorted<PointTriangleContact>(static_cast<int>(F_.rows()), threads, visit,
                                      [](const PointTriangleContact& l, const PointTriangleContact& r) {
                                        return l.vertex != r.vertex ? l.vertex < r.vertex : l.face < r.face;
                                      },
                                      point_triangle_);
}

void SelfContactFinder::findEdgeEdge(const MatrixX3dR& X, double radius_m, int threads) {
  // Edges in the buckets of every cell their box meets; each edge visits the cells of its box grown by the radius
  // and takes a later edge in the one cell holding the low corner of the two boxes' overlap (so each pair once).
  const int num_edges = static_cast<int>(edges_.size());
  for (int e = 0; e < num_edges; ++e) {
    const Eigen::Vector3d a = X.row(edges_[e][0]), b = X.row(edges_[e][1]);
    edge_lo_.row(e) = a.cwiseMin(b).transpose();
    edge_hi_.row(e) = a.cwiseMax(b).transpose();
    checkSpan(a.cwiseMin(b).array() - radius_m, a.cwiseMax(b).array() + radius_m, "an edge");
  }
  // Per edge, its buckets without repeats (entries_, in runs from entry_begin_).
  entry_begin_.assign(num_edges + 1, 0);
  for (int e = 0; e < num_edges; ++e) {
    edge_cell_[e] = cellOf(edge_lo_.row(e));
    entry_begin_[e + 1] = entry_begin_[e] + static_cast<int>(cellCount(edge_cell_[e], cellOf(edge_hi_.row(e))));
  }
  bucket_mask_ = maskFor(entry_begin_[num_edges]);
  entries_.resize(entry_begin_[num_edges]);
  bucket_begin_.assign(bucket_mask_ + 2, 0);
  for (int e = 0; e < num_edges; ++e) {
    int n = entry_begin_[e];
    forEachCell(edge_cell_[e], cellOf(edge_hi_.row(e)), [&](const Cell& cell) { entries_[n++] = bucketOf(cell); });
    std::sort(entries_.begin() + entry_begin_[e], entries_.begin() + n);
    const auto end = std::unique(entries_.begin() + entry_begin_[e], entries_.begin() + n);
    std::fill(end, entries_.begin() + n, bucket_mask_ + 1);  // repeats marked past the last bucket
    for (auto it = entries_.begin() + entry_begin_[e]; it != end; ++it) ++bucket_begin_[*it + 1];
  }
  for (std::uint32_t b = 0; b <= bucket_mask_; ++b) bucket_begin_[b + 1] += bucket_begin_[b];
  bucket_items_.resize(bucket_begin_[bucket_mask_ + 1]);
  fill_.assign(bucket_begin_.begin(), bucket_begin_.end() - 1);
  for (int e = 0; e < num_edges; ++e) {
    for (int n = entry_begin_[e]; n < entry_begin_[e + 1]; ++n) {
      if (entries_[n] <= bucket_mask_) bucket_items_[fill_[entries_[n]]++] = e;
    }
  }
  const int entries = static_cast<int>(bucket_items_.size());
  for (int d = 0; d < 6; ++d) packed_[d].resize(entries);
  for (int j = 0; j < entries; ++j) {
    for (int d = 0; d < 3; ++d) {
      packed_[d][j] = static_cast<float>(edge_lo_(bucket_items_[j], d));
      packed_[3 + d][j] = static_cast<float>(edge_hi_(bucket_items_[j], d));
    }
  }
  const double r2 = radius_m * radius_m;
  const auto visit = [&](int e, std::vector<EdgeEdgeContact>& out) {
    const auto [p0i, p1i] = edges_[e];
    const Eigen::Vector3d lo = edge_lo_.row(e).transpose().array() - radius_m;
    const Eigen::Vector3d hi = edge_hi_.row(e).transpose().array() + radius_m;
    const Cell clo = cellOf(lo);
    const FloatBox box(lo, hi);
    const float *l0 = packed_[0].data(), *l1 = packed_[1].data(), *l2 = packed_[2].data();
    const float *h0 = packed_[3].data(), *h1 = packed_[4].data(), *h2 = packed_[5].data();
    const auto passes = [&](int j) {
      return (l0[j] <= box.hi[0]) & (h0[j] >= box.lo[0]) & (l1[j] <= box.hi[1]) & (h1[j] >= box.lo[1]) &
             (l2[j] <= box.hi[2]) & (h2[j] >= box.lo[2]);
    };
    forEachCell(clo, cellOf(hi), [&](const Cell& cell) {
      const std::uint32_t k = bucketOf(cell);
      // A bucket's edges are in ascending order: the later ones start past e.
      const auto items = bucket_items_.begin();
      const int first = static_cast<int>(
          std::upper_bound(items + bucket_begin_[k], items + bucket_begin_[k + 1], e) - items);
      forEachPassing(first, bucket_begin_[k + 1], passes, [&](int j) {
        const int g = bucket_items_[j];
        const Eigen::Vector3d glo = edge_lo_.row(g), ghi = edge_hi_.row(g);
        if (!boxesOverlap(lo, hi, glo, ghi)) return;
        // The overlap's low corner's cell, by the floor's monotony the larger of the two boxes' low cells.
        const Cell& gc = edge_cell_[g];
        if (!sameCell({std::max(clo[0], gc[0]), std::max(clo[1], gc[1]), std::max(clo[2], gc[2])}, cell)) return;
        const auto [q0i, q1i] = edges_[g];
        if (p0i == q0i || p0i == q1i || p1i == q0i || p1i == q1i) return;
        const Eigen::Vector3d p0 = X.row(p0i), p1 = X.row(p1i), q0 = X.row(q0i), q1 = X.row(q1i);
        const Eigen::Vector2d st = closestSegmentParameters(p0, p1, q0, q1);
        const double d2 = ((p0 + st[0] * (p1 - p0)) - (q0 + st[1] * (q1 - q0))).squaredNorm();
        if (d2 < r2) out.push_back({e, g, st[0], st[1], std::sqrt(d2)});
      });
    });
  };
  collectSorted<EdgeEdgeContact>(num_edges, threads, visit,
                                 [](const EdgeEdgeContact& l, const EdgeEdgeContact& r) {
                                   return l.edge_a != r.edge_a ? l.edge_a < r.edge_a : l.edge_b < r.edge_b;
                                 },
                                 edge_edge_);
}

}  // namespace gp
