#pragma once
// Procedural SMPL motions: walk cycle, arm raises, and smooth random motion inside per-joint limits.

#include <string>

#include "garment_prediction/core/motion/motion.h"

namespace gp {

enum class ProceduralKind { kWalk, kArmRaise, kRandom };

struct ProceduralConfig {
  ProceduralKind kind = ProceduralKind::kWalk;
  double fps = 30.0;           ///< [Hz]
  double duration_s = 10.0;    ///< [s]
  double cycle_s = 1.1;        ///< walk stride / arm raise period [s]
  double intensity = 1.0;      ///< scales joint amplitudes, 0..1.5
  double pelvis_height_m = 0.0;  ///< root height above the floor [m] (trans_y offset)
  unsigned seed = 0;           ///< random motion only
  double random_max_hz = 0.5;  ///< random motion: highest frequency component [Hz]
};

/// Parses "walk", "arm_raise" or "random"; throws InputError otherwise.
ProceduralKind parseProceduralKind(const std::string& name);

/// Per-joint rotation limits [rad] as Euler angles (x, y, z) about SMPL's axes: lower and upper bounds.
void smplJointLimits(int joint, Eigen::Vector3d& lower_rad, Eigen::Vector3d& upper_rad);

/// Makes the motion; deterministic for a given config. Throws InputError on non-positive fps or duration.
Motion makeProceduralMotion(const ProceduralConfig& config);

}  // namespace gp
