#pragma once
// The solver's settings in YAML, for the sources that read and write them: scene files (loadScene, sceneToYaml;
// cloth_scene.h) and a dataset's solver.yaml (garment_dataset.h).
//
// The common settings are flat keys (solver or method, substeps, stretch_iterations, ...); each method's own
// settings are a map of its Config's fields under the method's name:
//   xpbd: {long_range_attachments: true}
//   projective: {chebyshev_rho: 0.9, contact_stiffness_n_m: 2000}
//   vbd: {chebyshev_rho: 0.9, contact_stiffness_n_m: 2000, coarse_correction: true, anderson_window: 0,
//         hold_pinched: false, hold_release_stretch: 0, self_collision: false, ...}
//   newton: {contact_stiffness_n_m: 2000, hold_pinched: false}
// Files written before the solver had one Config per method hold them as flat keys instead, one value for every
// method that has the setting; they are read that way: chebyshev_rho (projective, vbd), contact_stiffness_n_m
// (projective, vbd, newton), coarse_correction and anderson_window (vbd), hold_pinched (vbd, newton),
// long_range_attachments (xpbd). Later keys override earlier ones.

#include <string>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/physics/solver_config.h"

namespace gp {

/// Writes the four methods' maps (xpbd, projective, vbd, newton) into the map being emitted.
void emitMethodConfigs(YAML::Emitter& out, const SolverConfig& config);

/// If `key` is a method's map or one of the flat keys of before, reads `value` into config and returns true; false
/// for any other key. Throws FileError naming `file` and the key for a method's entry that is not a map or holds an
/// unknown setting (`vbd.sweeps`); a value of the wrong type throws YAML::Exception.
bool readMethodConfigKey(const std::string& key, const YAML::Node& value, const std::string& file,
                         SolverConfig& config);

}  // namespace gp
