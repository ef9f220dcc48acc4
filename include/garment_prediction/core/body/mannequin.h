#pragma once
// The procedural mannequin: a SMPL-compatible body made of round cones blended into one watertight surface.
//
// Why: the official SMPL model cannot be shipped. The mannequin has SMPL's 24 joints in SMPL's T-pose layout,
// so SMPL poses drive it unchanged, and its analytic signed distance (body_primitive.h) makes body collision
// cheap. Its surface is the zero set of the smooth union of its primitives, meshed with CGAL's surface mesher
// and remeshed isotropically. Shape coefficients are linear like SMPL's:
//   beta0 height (uniform scale about the floor, +6 %/unit), beta1 girth (all limbs and torso, +12 % radius/unit),
//   beta2 torso girth (+12 %/unit), beta3 leg length (+6 %/unit), beta4 arm length (+6 %/unit),
//   beta5 shoulder width (+3 cm/unit), beta6 hip width (+2 cm/unit), beta7 head size (+8 %/unit),
//   beta8 and beta9 unused (zero blend shapes, kept for SMPL's 10-vector).
// The mannequin has no pose blend shapes (posedirs are zero); the skinning supports them for SMPL proper.

#include "garment_prediction/core/body/body_model.h"

namespace gp {

struct MannequinConfig {
  int target_vertices = 4000;   ///< approximate vertex count of the body mesh
  double blend_m = 0.035;       ///< smooth-union blend radius between primitives [m]
  double skin_softness_m = 0.02;  ///< spread of skinning weights across primitive boundaries [m]
};

/// Rest joint positions of the mannequin in SMPL's T-pose [m], SMPL frame (y up, feet at y = floor).
Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor> mannequinRestJoints();

/// The mannequin's primitives in the rest pose, with their shape derivatives.
std::vector<BodyPrimitive> mannequinPrimitives();

/// Builds the full body model (mesh, weights, regressor, blend shapes, primitives). Reproducible in a fresh
/// process (CGAL's surface mesher breaks ties by memory address, so a second build in one process may differ).
BodyModel buildMannequin(const MannequinConfig& config = MannequinConfig());

/// The body model on a given mesh of the primitives' surface (within a few mm of it): weights, regressor, blend
/// shapes and primitives made again without remeshing, so garments and models made on that mesh stay valid (the
/// mesher's output differs between CGAL versions and machines). The blend shapes of girth, torso girth, shoulders,
/// hips and head are fitted to the primitives: the least-squares line through the vertices moved by the beta's field
/// at +-0.5, +-1 and +-1.5 and put back at their template distance from the primitives shaped so, the correction
/// smoothed over two rings; so the mesh rviz shows stays on the body the cloth meets (within the blend shapes'
/// linearity: not in the crotch, where the thighs' cones overlap).
BodyModel buildMannequinOn(const TriangleMesh& surface, const MannequinConfig& config = MannequinConfig());

}  // namespace gp
