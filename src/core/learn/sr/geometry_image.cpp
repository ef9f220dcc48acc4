#include "garment_prediction/core/learn/sr/geometry_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Geometry>

#include "garment_prediction/core/util/error.h"

namespace gp {

MatrixX2dR gridUv(int nx, int ny) {
  if (nx < 2 || ny < 2) throw InputError("grid uv: need at least 2 x 2 vertices");
  MatrixX2dR uv(nx * ny, 2);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) uv.row(j * nx + i) << static_cast<double>(i) / (nx - 1), static_cast<double>(j) / (ny - 1);
  }
  return uv;
}

namespace {

// Barycentric coordinates of p in triangle (a, b, c); false for a degenerate triangle.
bool barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                 Eigen::Vector3d& w) {
  const Eigen::Vector2d e0 = b - a, e1 = c - a, d = p - a;
  const double det = e0.x() * e1.y() - e0.y() * e1.x();
  if (std::abs(det) < 1e-300) return false;
  const double l1 = (d.x() * e1.y() - d.y() * e1.x()) / det;
  const double l2 = (e0.x() * d.y() - e0.y() * d.x()) / det;
  w << 1.0 - l1 - l2, l1, l2;
  return true;
}

}  // namespace

GeometryImageSampler makeImageSampler(const MatrixX2dR& uv, const MatrixX3iR& F, int n) {
  if (n < 2) throw InputError("geometry image: the side must be at least 2 pixels");
  if (uv.rows() == 0 || F.rows() == 0) throw InputError("geometry image: empty parameterization");
  if (!uv.allFinite() || uv.minCoeff() < -1e-9 || uv.maxCoeff() > 1.0 + 1e-9) {
    throw InputError("geometry image: uv must lie in the unit square");
  }
  if (F.minCoeff() < 0 || F.maxCoeff() >= uv.rows()) throw InputError("geometry image: a face index is out of range");
  // Bucket the triangles by their uv bounding boxes on a grid of about one triangle per cell.
  const int cells = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(F.rows()))));
  std::vector<std::vector<int>> bucket(cells * cells);
  auto cell = [cells](double x) { return std::clamp(static_cast<int>(x * cells), 0, cells - 1); };
  for (int f = 0; f < F.rows(); ++f) {
    Eigen::Vector2d lo = uv.row(F(f, 0)), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(uv.row(F(f, k)).transpose());
      hi = hi.cwiseMax(uv.row(F(f, k)).transpose());
    }
    for (int y = cell(lo.y()); y <= cell(hi.y()); ++y) {
      for (int x = cell(lo.x()); x <= cell(hi.x()); ++x) bucket[y * cells + x].push_back(f);
    }
  }
  GeometryImageSampler s;
  s.n = n;
  s.num_vertices = static_cast<int>(uv.rows());
  s.corners.resize(n * n, 3);
  s.weights.resize(n * n, 3);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      const Eigen::Vector2d p(static_cast<double>(c) / (n - 1), static_cast<double>(r) / (n - 1));
      // The triangle where the smallest barycentric coordinate is largest: the containing one (>= 0), or on the
      // border by rounding the nearest.
      double best = -std::numeric_limits<double>::infinity();
      int best_f = -1;
      Eigen::Vector3d best_w;
      const int cx = cell(p.x()), cy = cell(p.y());
      for (int y = std::max(0, cy - 1); y <= std::min(cells - 1, cy + 1) && best < 0; ++y) {
        for (int x = std::max(0, cx - 1); x <= std::min(cells - 1, cx + 1); ++x) {
          for (int f : bucket[y * cells + x]) {
            Eigen::Vector3d w;
            if (!barycentric(p, uv.row(F(f, 0)), uv.row(F(f, 1)), uv.row(F(f, 2)), w)) continue;
            if (w.minCoeff() > best) {
              best = w.minCoeff();
              best_f = f;
              best_w = w;
            }
          }
        }
      }
      if (best_f < 0 || best < -1.0) {
        throw InputError("geometry image: pixel (" + std::to_string(r) + ", " + std::to_string(c) +
                         ") lies outside the parameterization (it does not cover the unit square)");
      }
      best_w = best_w.cwiseMax(0.0);
      best_w /= best_w.sum();
      s.corners.row(r * n + c) = F.row(best_f);
      s.weights.row(r * n + c) = best_w.cast<float>().transpose();
    }
  }
  return s;
}

void sampleImage(const GeometryImageSampler& s, const MatrixX3fR& V, std::vector<float>& image) {
  if (V.rows() != s.num_vertices) {
    throw InputError("geometry image: the mesh has " + std::to_string(V.rows()) + " vertices, the sampler " +
                     std::to_string(s.num_vertices));
  }
  const int m = s.n * s.n;
  image.resize(3 * m);
  for (int p = 0; p < m; ++p) {
    const Eigen::RowVector3f x = s.weights(p, 0) * V.row(s.corners(p, 0)) + s.weights(p, 1) * V.row(s.corners(p, 1)) +
                                 s.weights(p, 2) * V.row(s.corners(p, 2));
    image[p] = x.x();
    image[m + p] = x.y();
    image[2 * m + p] = x.z();
  }
}

MatrixX3iR imageFaces(int n) {
  MatrixX3iR F(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int r = 0; r + 1 < n; ++r) {
    for (int c = 0; c + 1 < n; ++c) {
      const int a = r * n + c, b = a + 1, d = a + n, e = d + 1;
      // The diagonal a-e rises with u and v: counter-clockwise in uv, like makeGrid's faces.
      F.row(f++) << a, b, e;
      F.row(f++) << a, e, d;
    }
  }
  return F;
}

void imageVertices(const std::vector<float>& image, int n, MatrixX3fR& V) {
  const int m = n * n;
  if (n < 2 || static_cast<int>(image.size()) != 3 * m) {
    throw InputError("geometry image: expected 3 x " + std::to_string(n) + " x " + std::to_string(n) + " values, got " +
                     std::to_string(image.size()));
  }
  V.resize(m, 3);
  for (int p = 0; p < m; ++p) V.row(p) << image[p], image[m + p], image[2 * m + p];
}

MatrixX3fR imageVertices(const std::vector<float>& image, int n) {
  MatrixX3fR V;
  imageVertices(image, n, V);
  return V;
}

FeatureSmoother::FeatureSmoother(const MatrixX3iR& F, int nv) : F_(F) {
  if (F.rows() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= nv)) throw InputError("smoothing: a face index is out of range");
  // 1-ring neighbours and boundary flags from the faces (an edge seen once is on the boundary).
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * F.rows());
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::vector<int>> ring(nv);
  boundary_.assign(nv, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    ring[edges[i].first].push_back(edges[i].second);
    ring[edges[i].second].push_back(edges[i].first);
    if (j - i == 1) boundary_[edges[i].first] = boundary_[edges[i].second] = 1;
    i = j;
  }
  ring_begin_.assign(1, 0);
  for (const auto& r : ring) {
    ring_.insert(ring_.end(), r.begin(), r.end());
    ring_begin_.push_back(static_cast<int>(ring_.size()));
  }
}

void FeatureSmoother::apply(MatrixX3fR& V, const FeatureSmoothingConfig& config) {
  const int nv = static_cast<int>(boundary_.size());
  if (V.rows() != nv) throw InputError("smoothing: the mesh has " + std::to_string(V.rows()) + " vertices, not " + std::to_string(nv));
  const float inv_2s2 = static_cast<float>(1.0 / (2.0 * config.range_sigma_m * config.range_sigma_m));
  for (int it = 0; it < config.iterations; ++it) {
    // Area-weighted normals (the unnormalized face normals summed).
    N_.setZero(nv, 3);
    for (int f = 0; f < F_.rows(); ++f) {
      const Eigen::RowVector3f a = V.row(F_(f, 0)), b = V.row(F_(f, 1)), c = V.row(F_(f, 2));
      const Eigen::RowVector3f n = (b - a).cross(c - a);
      for (int k = 0; k < 3; ++k) N_.row(F_(f, k)) += n;
    }
    out_ = V;
    for (int i = 0; i < nv; ++i) {
      const float len = N_.row(i).norm();
      if (boundary_[i] || ring_begin_[i] == ring_begin_[i + 1] || !(len > 0)) continue;
      const Eigen::RowVector3f nrm = N_.row(i) / len, p = V.row(i);
      float sum = 0.0f, wsum = 0.0f;
      for (int k = ring_begin_[i]; k < ring_begin_[i + 1]; ++k) {
        const float h = nrm.dot(V.row(ring_[k]) - p);
        const float w = std::exp(-h * h * inv_2s2);
        sum += w * h;
        wsum += w;
      }
      if (wsum > 0) out_.row(i) = p + (sum / wsum) * nrm;
    }
    V.swap(out_);
  }
}

}  // namespace gp
