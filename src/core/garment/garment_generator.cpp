#include "garment_prediction/core/garment/garment_generator.h"

#include <cmath>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/mesh/mesh_processing.h"

namespace gp {

namespace {
struct Cut {
  Eigen::Vector3d n;  // removes n . x + d > 0
  double d;
};

bool inGarment(GarmentStyle style, const BodyPrimitive& q) {
  switch (style) {
    case GarmentStyle::kLongSleeves:
      return q.region == BodyRegion::kTorso || q.region == BodyRegion::kHips || q.region == BodyRegion::kNeck ||
             q.region == BodyRegion::kUpperArm || q.region == BodyRegion::kForearm ||
             (q.region == BodyRegion::kHand && (q.joint == 20 || q.joint == 21));  // the cuff past the wrist
    case GarmentStyle::kShortSleeves:
      return q.region == BodyRegion::kTorso || q.region == BodyRegion::kHips || q.region == BodyRegion::kNeck ||
             q.region == BodyRegion::kUpperArm;
    case GarmentStyle::kTrousers:
      return q.region == BodyRegion::kHips || q.region == BodyRegion::kThigh || q.region == BodyRegion::kShin ||
             (q.region == BodyRegion::kTorso && q.joint == 3);
  }
  return false;
}
}  // namespace

GarmentStyle parseGarmentStyle(const std::string& name) {
  if (name == "long_sleeves") return GarmentStyle::kLongSleeves;
  if (name == "short_sleeves") return GarmentStyle::kShortSleeves;
  if (name == "trousers") return GarmentStyle::kTrousers;
  throw InputError("unknown garment style '" + name + "' (expected long_sleeves, short_sleeves or trousers)");
}

std::string garmentStyleName(GarmentStyle style) {
  switch (style) {
    case GarmentStyle::kLongSleeves:
      return "long_sleeves";
    case GarmentStyle::kShortSleeves:
      return "short_sleeves";
    case GarmentStyle::kTrousers:
      return "trousers";
  }
  return "unknown";
}

int defaultGarmentVertices(GarmentStyle style) {
  switch (style) {
    case GarmentStyle::kLongSleeves:
      return 9700;
    case GarmentStyle::kShortSleeves:
      return 7700;
    case GarmentStyle::kTrousers:
      return 4700;
  }
  return 5000;
}

TriangleMesh makeGarment(const BodyModel& body, const GarmentConfig& config) {
  if (body.primitives.empty()) throw InputError("garment generator: the body model has no primitives (use the mannequin)");
  if (config.target_vertices < 100) throw InputError("garment generator: target_vertices must be at least 100");
  // Landmarks from the body's own joints, so a reshaped mannequin gets a garment that fits it.
  const Eigen::MatrixXd J = body.j_regressor * body.v_template;
  auto y = [&](int j) { return J(j, 1); };
  auto x = [&](int j) { return std::abs(J(j, 0)); };

  std::vector<BodyPrimitive> prims;
  for (BodyPrimitive q : body.primitives) {
    if (!inGarment(config.style, q)) continue;
    const bool limb = q.region == BodyRegion::kUpperArm || q.region == BodyRegion::kForearm ||
                      q.region == BodyRegion::kHand || q.region == BodyRegion::kThigh || q.region == BodyRegion::kShin;
    const double ease = limb ? config.limb_ease_m : config.torso_ease_m;
    q.ra_m += ease;
    q.rb_m += ease;
    prims.push_back(q);
  }
  const double blend_m = 0.05;
  const ImplicitFunction f = [&](const Eigen::Vector3d& p) { return unionDistance(prims, p, blend_m); };

  std::vector<Cut> cuts;
  Eigen::Vector3d inside;
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0);
  if (config.style == GarmentStyle::kTrousers) {
    inside = Eigen::Vector3d(0.0, y(0), J(0, 2));
    cuts.push_back({ey, -(y(3) + 0.01)});          // waistband just above spine1
    cuts.push_back({-ey, y(7) + 0.07});            // leg hems above the ankles
  } else {
    inside = Eigen::Vector3d(0.0, y(6), J(6, 2));
    const double cuff =
        config.style == GarmentStyle::kLongSleeves ? x(20) + config.cuff_past_wrist_m : 0.5 * (x(16) + x(18));
    cuts.push_back({-ey, y(1) + 0.01});            // hem at the hip line
    cuts.push_back({ey, -(y(12) + 0.03)});         // collar above the shoulders, through the neck tube
    cuts.push_back({ex, -cuff});                   // left cuff
    cuts.push_back({-ex, -cuff});                  // right cuff
  }

  const double rough_edge = edgeLengthForVertexCount(1.2, config.target_vertices);
  TriangleMesh mesh = meshImplicitSurface(f, inside, 1.6, 0.7 * rough_edge, 0.0015);
  for (const Cut& c : cuts) mesh = clipByPlane(mesh, c.n, c.d);

  TriangleMesh out = remeshToVertexCount(mesh, config.target_vertices, config.remesh_iterations);
  validateMesh(out, "generated " + garmentStyleName(config.style));
  return out;
}

}  // namespace gp
