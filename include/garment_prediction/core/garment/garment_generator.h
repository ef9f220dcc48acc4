#pragma once
// Procedural garments fitted to the mannequin: long-sleeve shirt, short-sleeve T-shirt, trousers.
//
// A garment is the offset surface of a subset of the mannequin's primitives (torso and arms for shirts, hips
// and legs for trousers), each inflated by its ease, meshed as one closed implicit surface, cut open by planes
// at the hem, collar, cuffs or waist (CGAL clip), and remeshed isotropically (CGAL) to a target vertex count.

#include <string>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

enum class GarmentStyle { kLongSleeves, kShortSleeves, kTrousers };

/// "long_sleeves" | "short_sleeves" | "trousers"; throws InputError otherwise.
GarmentStyle parseGarmentStyle(const std::string& name);
std::string garmentStyleName(GarmentStyle style);

struct GarmentConfig {
  GarmentStyle style = GarmentStyle::kLongSleeves;
  int target_vertices = 9700;   ///< paper scale: long sleeves ~9.7k, short sleeves ~7.7k, trousers ~4.7k
  double torso_ease_m = 0.015;  ///< offset from the torso surface [m]
  double limb_ease_m = 0.02;    ///< offset from arms and legs [m] (sleeves and legs hang looser)
  /// Long sleeves: the cuff this far past the wrist joint in the rest (T) pose [m]. A sleeve cut with the arms out
  /// is drawn up the arm as they come down (its top fibre passes over the shoulder: about the arm's radius times
  /// the angle, 5-6 cm on the mannequin), so it is cut long enough to reach the wrist with the arms down.
  double cuff_past_wrist_m = 0.03;
  int remesh_iterations = 5;
};

/// Default vertex count of a style at the paper's scale.
int defaultGarmentVertices(GarmentStyle style);

/// Builds the garment on `body` (which must have primitives, i.e. be the mannequin). Rest pose, SMPL frame.
/// The result is a manifold, consistently oriented, open mesh. Throws InputError if the body has no primitives.
TriangleMesh makeGarment(const BodyModel& body, const GarmentConfig& config);

}  // namespace gp
