#pragma once
// Opening a motion by name: a BVH file path or "procedural:<kind>".

#include <string>

#include "garment_prediction/core/motion/motion.h"
#include "garment_prediction/core/motion/procedural_motion.h"
#include "garment_prediction/core/motion/retarget.h"

namespace gp {

struct MotionSourceConfig {
  std::string joint_map_path;        ///< YAML joint map for BVH files
  ProceduralConfig procedural;       ///< used for "procedural:<kind>"; kind is taken from the name
};

/// "procedural:walk" | "procedural:arm_raise" | "procedural:random" | path/to/file.bvh. BVH clips lose leading
/// frames that jump discontinuously into the motion (dropDiscontinuousStart: the CMU files' calibration frame).
/// Throws FileError / InputError naming what was wrong.
Motion openMotion(const std::string& spec, const SmplBody& body, const MotionSourceConfig& config,
                  RetargetReport* report = nullptr);

}  // namespace gp
