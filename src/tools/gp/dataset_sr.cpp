// gp dataset --scene: paired coarse (free) and fine (tracking) simulations of a grid scene, resumable.

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/dataset/sr_dataset.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {

void runSrDataset(const std::string& scene_name, const std::string& out, SrDatasetConfig config) {
  namespace fs = std::filesystem;
  const std::string scene_path = dataDir() + "/config/scenes/" + scene_name + ".yaml";
  if (!fs::exists(scene_path)) throw InputError("--scene " + scene_name + ": no scene file " + scene_path);
  const SceneConfig base = loadScene(scene_path, dataDir());
  if (base.kind == SceneKind::kGarment) throw InputError("--scene " + scene_name + ": a garment scene (use --garment)");
  fs::create_directories(out);
  // The plan is written once: a resumed run keeps the plan and settings it started with.
  const std::string plan_path = out + "/plan.yaml";
  std::vector<SrSequenceSpec> plan;
  if (fs::exists(plan_path)) {
    loadSrPlan(plan_path, config, plan);
  } else {
    plan = defaultSrPlan(config);
    writeFileAtomically(plan_path, [&](std::ostream& o) { o << srPlanYaml(config, plan); });
  }
  std::vector<const SrSequenceSpec*> todo;
  for (const SrSequenceSpec& s : plan) {
    if (!fs::exists(out + "/" + s.name + "_fine.h5")) todo.push_back(&s);
  }
  std::printf("%s: %zu sequences in the plan, %zu to simulate (%d frames; coarse %dx%d at %d substeps, fine %dx%d at "
              "%d substeps tracking it)\n",
              out.c_str(), plan.size(), todo.size(), config.frames, config.coarse_grid, config.coarse_grid,
              config.coarse_substeps, config.fine_grid, config.fine_grid, config.fine_substeps);
  const auto t0 = std::chrono::steady_clock::now();
  long total = 0;
  for (const SrSequenceSpec* s : todo) total += config.frames * (s->validation ? 3 : 2);
  Progress progress("dataset " + scene_name, total);
  long done = 0;
  for (const SrSequenceSpec* s : todo) {
    const SrPair pair = simulateSrPair(base, *s, config, s->validation,
                                       [&](int f, int) { progress.update(done + f); });
    done += config.frames * (s->validation ? 3 : 2);
    // The fine file last: its presence marks the entry done.
    if (s->validation) saveSequence(pair.fine_free, out + "/" + s->name + "_fine_free.h5");
    saveSequence(pair.coarse, out + "/" + s->name + "_coarse.h5");
    saveSequence(pair.fine, out + "/" + s->name + "_fine.h5");
  }
  progress.finish();
  std::printf("simulated %zu pairs in %.0f s\n", todo.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace gp::cli
