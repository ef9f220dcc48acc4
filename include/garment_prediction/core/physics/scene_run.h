#pragma once
// A scene run from its first frame: the sequence file's contents (gp simulate, the datasets, gp eval's physics).

#include <functional>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_sequence.h"

namespace gp {

/// Called after every simulated frame with the count done, the scene and the step's time [s]; it may change the
/// scene's solver quality for the frames after (ClothSolver::setQuality).
using SimulationCallback = std::function<void(int frames_done, ClothScene& scene, double step_s)>;

/// An empty sequence of `scene` (built from `config`): its metadata and rest mesh, no frames yet.
ClothSequence emptySequence(const SceneConfig& config, const ClothScene& scene);

/// Runs `config` for `frames` frames and returns the sequence (poses included for garment scenes). Throws
/// InputError naming the frame if the simulation blows up.
ClothSequence simulateScene(const SceneConfig& config, int frames, const SimulationCallback& on_frame = {});

}  // namespace gp
