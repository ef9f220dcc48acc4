#include "garment_prediction/core/physics/scene_run.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

ClothSequence emptySequence(const SceneConfig& config, const ClothScene& scene) {
  ClothSequence seq;
  seq.scene = config.name;
  seq.scene_yaml = sceneToYaml(config);
  seq.material = config.material;
  seq.fps = 1.0 / config.solver.frame_dt_s;
  seq.substeps = config.solver.substeps;
  seq.rest.V = scene.solver().positions();
  seq.rest.F = scene.solver().faces();
  seq.first_motion_frame = scene.firstMotionFrame();
  return seq;
}

ClothSequence simulateScene(const SceneConfig& config, int frames, const SimulationCallback& on_frame) {
  if (frames < 1) throw InputError("frames must be at least 1");
  ClothScene scene(config);
  ClothSequence seq = emptySequence(config, scene);
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    scene.step();
    const double step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!scene.solver().positions().allFinite()) {
      throw InputError(config.name + ": simulation blew up at frame " + std::to_string(f) + " (non-finite positions)");
    }
    seq.frames.push_back(scene.solver().positions().cast<float>());
    if (scene.bodyPose()) seq.poses.push_back(*scene.bodyPose());
    if (on_frame) on_frame(f + 1, scene, step_s);
  }
  seq.first_motion_frame = std::min(seq.first_motion_frame, frames);
  return seq;
}

}  // namespace gp
