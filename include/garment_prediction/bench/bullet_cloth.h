#pragma once
// Bullet's soft-body cloth (Debian's libbullet) on the flag scene: the peer our solver is benchmarked against.
// The flag is the same grid, pole, mass, wind schedule, gravity and air density; Bullet's own cloth model
// (mass-spring links with its position solver, two-sided lift/drag aerodynamics) stands in for ours.

#include <vector>

#include "garment_prediction/core/physics/cloth_scene.h"

namespace gp {

struct BulletRun {
  std::vector<MatrixX3dR> frames;  ///< vertex positions per frame, our grid's vertex order [m]
  double ms_per_frame = 0.0;
  bool finite = true;
};

/// Simulates `frames` frames of a flag scene with Bullet at `substeps` fixed substeps per frame.
/// Throws InputError if the scene is not a flag.
BulletRun runBulletFlag(const SceneConfig& flag, int substeps, int frames);

}  // namespace gp
