#pragma once
// Shared fixtures for the core tests: the shipped mannequin and garments, and a scratch directory.

#include <memory>
#include <string>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp_test {

/// The shipped mannequin (models/mannequin.h5), loaded once.
std::shared_ptr<const gp::BodyModel> mannequin();

/// A shipped garment (models/<name>.obj), loaded once per name.
const gp::TriangleMesh& garment(const std::string& name);

/// A path in the test scratch directory (created on first use).
std::string tmpPath(const std::string& name);

std::string sourcePath(const std::string& relative);

/// Four corners (rows of V, 4 x 3) as two triangles, (0, 2, 1) and (1, 2, 3): v0-v3 is the quad's diagonal.
inline gp::TriangleMesh quad(const gp::MatrixX3dR& V) {
  gp::TriangleMesh m;
  m.V = V;
  m.F.resize(2, 3);
  m.F << 0, 2, 1, 1, 2, 3;
  return m;
}

/// A capsule along x from -0.2 to 0.2 m at height y, radius 5 cm, on `joint` (the pinch tests' torso and arm).
inline gp::BodyPrimitive capsuleAlongX(double y_m, int joint = 0) {
  gp::BodyPrimitive p;
  p.a_m = {-0.2, y_m, 0.0};
  p.b_m = {0.2, y_m, 0.0};
  p.ra_m = p.rb_m = 0.05;
  p.joint = joint;
  return p;
}

}  // namespace gp_test
