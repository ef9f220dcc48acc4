#pragma once
// A garment graded to another body without its layers passing through each other. Grading moves each garment vertex
// with the body part it is bound to (GarmentSkinner::refreshShape); where a shape brings two parts together (narrower
// hips bring the legs' inner sides together), the layers over them would cross, and a solver started from crossed
// layers keeps them crossed (its contact takes a pair's side from where the pair is). Here the garment goes from its
// template's placement to the graded one along the straight path in steps; after each step, each vertex-triangle and
// edge-edge pair found near before the step is pushed apart along its direction there (a position projection) until
// it is as far apart as in the template, or the thickness, whichever is less: a layer stops beside the other instead
// of passing through, and layers the template has closer than the thickness stay as close.

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct LayeredGradingConfig {
  int steps = 20;              ///< steps along the path, > 0
  int iterations = 10;         ///< projection sweeps after each step, > 0
  double thickness_m = 0.003;  ///< the gap kept between two layers that meet [m], > 0
  /// The displacement smoothed over the garment's edges first (vertex_smoothing.h), >= 0: a body's blend shapes
  /// can part at a crease (the crotch), and the garment bound across it would fold there.
  int smoothing_iterations = 20;
};

/// `from` (#V x 3 [m], its layers apart) moved to `to` over the faces F as above; the end positions are `from` plus
/// the smoothed displacement wherever no two layers met on the way, and `to` itself if nothing moves. Throws
/// InputError on a size mismatch, a non-finite position or a setting out of range.
MatrixX3dR gradeWithoutCrossing(const MatrixX3dR& from, const MatrixX3dR& to, const MatrixX3iR& F,
                                const LayeredGradingConfig& config = LayeredGradingConfig());

}  // namespace gp
