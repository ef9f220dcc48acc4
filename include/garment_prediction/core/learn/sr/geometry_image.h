#pragma once
// Geometry images (Gu, Gortler and Hoppe 2002; paper sec. 3.4 and 3.6.3): a mesh with one boundary, mapped onto
// the unit square, sampled on an n x n grid of that square with barycentric weights found once (eq. 11) and reused
// every frame; an image turned back into a mesh (grid faces split along one diagonal) and denoised while keeping
// its folds.
//
// Layout: an image is 3 planes of n x n floats (x, then y, then z; each row-major, row = v, column = u), the
// layout a convolution takes. Pixel (r, c) sits at uv = (c / (n - 1), r / (n - 1)): the image's corners are the
// square's corners, so the boundary of the mesh is sampled, and a grid mesh of n x n vertices is its own image.

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

using MatrixX2dR = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// The fixed sampling of one mesh: each pixel's face and barycentric weights.
struct GeometryImageSampler {
  int n = 0;                  ///< image side [pixels], >= 2
  MatrixX3iR corners;         ///< n*n x 3: the vertices of the face each pixel falls in
  MatrixX3fR weights;         ///< n*n x 3: their barycentric weights (non-negative, sum 1)
  int num_vertices = 0;       ///< vertices of the mesh it samples
};

/// The grid scenes' own 2D coordinates (makeGrid's vertex order): vertex j * nx + i at (i / (nx - 1), j / (ny - 1)).
MatrixX2dR gridUv(int nx, int ny);

/// Locates every pixel of an n x n image in the triangles (uv, F) of a parameterization of the unit square.
/// Pixels that fall outside every triangle by rounding (on the border) take the nearest triangle's clamped
/// weights. Throws InputError on n < 2, uv outside [0, 1]^2 by more than 1e-9, sizes that differ, or a pixel
/// farther than one pixel from every triangle (the parameterization does not cover the square).
GeometryImageSampler makeImageSampler(const MatrixX2dR& uv, const MatrixX3iR& F, int n);

/// Samples positions V (#V x 3 [m]) into `image` (3 * n * n floats, resized). Throws InputError on a size mismatch.
void sampleImage(const GeometryImageSampler& sampler, const MatrixX3fR& V, std::vector<float>& image);

/// The faces of an n x n image's mesh: each grid cell split along its positive-slope diagonal (paper sec. 3.6.3).
MatrixX3iR imageFaces(int n);

/// The vertices of an image's mesh (n*n x 3 [m], pixel r * n + c). Throws InputError unless image has 3 n^2 values.
MatrixX3fR imageVertices(const std::vector<float>& image, int n);
/// The same into V (resized only when its size differs).
void imageVertices(const std::vector<float>& image, int n, MatrixX3fR& V);

struct FeatureSmoothingConfig {
  int iterations = 1;            ///< passes, >= 0
  double range_sigma_m = 0.004;  ///< heights above the tangent plane beyond ~2 sigma (folds) barely move a vertex [m]
};

/// Feature-preserving smoothing of noise on a predicted mesh (paper sec. 3.6.3 names "Laplacian smoothing with
/// feature preservation" without formulas; we implement the bilateral filter of Fleishman, Drori and Cohen-Or 2003
/// on the 1-ring): each interior vertex moves along its normal by the average height of its neighbours above its
/// tangent plane, weighted by exp(-h^2 / 2 sigma^2), so small noise is removed and large heights (folds) are kept;
/// boundary vertices stay. The 1-rings are found once per topology.
class FeatureSmoother {
 public:
  FeatureSmoother(const MatrixX3iR& F, int num_vertices);
  /// In place on V (#V x 3 [m]). Throws InputError if V has another vertex count.
  void apply(MatrixX3fR& V, const FeatureSmoothingConfig& config);

 private:
  MatrixX3iR F_;
  std::vector<int> ring_begin_, ring_;  ///< 1-ring neighbours (CSR)
  std::vector<char> boundary_;
  MatrixX3fR out_, N_;
};

}  // namespace gp
