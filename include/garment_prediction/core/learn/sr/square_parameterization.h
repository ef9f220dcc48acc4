#pragma once
// A fixed square-boundary parameterization of a mesh with one boundary (paper sec. 3.4): the boundary goes onto
// the unit square's border by arc length (CGAL picks the four corners), the interior by CGAL's iterative authalic
// parameterizer (area-preserving, Jain et al. 2019) or, for comparison, the discrete conformal map. What the
// geometry images of a non-grid cloth are sampled on (geometry_image.h).

#include <string>

#include "garment_prediction/core/learn/sr/geometry_image.h"

namespace gp {

enum class ParameterizationMethod { kIterativeAuthalic, kDiscreteConformal };

struct ParameterizationReport {
  int flipped_faces = 0;        ///< faces whose uv orientation differs from the majority's
  /// Sander et al. 2001's L2 stretch over the mesh, each side scaled so the total areas match: 1 is isometric.
  double l2_stretch = 0.0;
  double max_stretch = 0.0;     ///< largest per-face L-infinity stretch (area-normalized)
};

/// uv (#V x 2) in [0, 1]^2. Throws InputError unless the mesh is valid with exactly one boundary, and when CGAL
/// reports a failure (named).
MatrixX2dR squareParameterization(const TriangleMesh& mesh, ParameterizationMethod method,
                                  ParameterizationReport* report = nullptr, int iterations = 15);

/// The report's measures for any uv of the mesh.
ParameterizationReport measureParameterization(const TriangleMesh& mesh, const MatrixX2dR& uv);

}  // namespace gp
