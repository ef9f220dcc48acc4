#pragma once
// Binding a garment to the body (paper eq. 8-9): every garment vertex is attached to its nearest point on the
// rest body surface, takes that point's skinning weights, and keeps its offset D from it.

#include <Eigen/Core>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/body/sparse_weights.h"

namespace gp {

struct GarmentBinding {
  Eigen::VectorXi body_face;   ///< #G: nearest body triangle
  MatrixX3dR barycentric;      ///< #G x 3: nearest point's barycentric coordinates on that triangle
  MatrixX3dR offset_m;         ///< #G x 3: D = garment rest vertex - nearest body point [m], SMPL frame
  SparseWeights weights;       ///< #G: interpolated body weights (4 largest)
  double max_distance_m = 0;   ///< largest |D|
};

/// The rest body a garment is bound to.
enum class BindingBody {
  /// Betas 0, the body the garment was made for; a shape then carries it by the body's displacement (paper eq. 9,
  /// the truth's grading): every shape starts with its garment at rest around it. What the node, gp eval, the
  /// datasets' features and the truth bind with.
  kTemplate,
  /// The body as it is shaped now: a garment made for that shape (the truth's sequences made before the fit).
  kCurrentShape,
};

/// Binds garment rest vertices G (#G x 3, same frame and pose as that rest body) to `body` at `at`.
/// Throws InputError if G is empty or not finite.
GarmentBinding bindGarment(const SmplBody& body, const MatrixX3dR& G_rest, BindingBody at = BindingBody::kTemplate);

}  // namespace gp
