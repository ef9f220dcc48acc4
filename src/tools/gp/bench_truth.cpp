// gp bench truth: what physics itself cannot repeat. A garment scene's run against the same run started from its
// rest garment moved by seeded noise of at most a few micrometres (per vertex, every motion frame: mean, p99 and the
// worst frame's mean), against the run at half the step (twice the substeps), and against runs at other settings
// (--setting: what a cheaper truth costs), so a model's error stands beside the truth's own floor.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "commands.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/physics/scene_run.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/sequence_distance.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {

namespace {

struct BenchTruthOptions {
  std::vector<std::string> scenes = {"long_sleeves"};
  std::string motion, out = "docs/bench/truth_floor.csv";
  int plan_shape = 0;  ///< the training plan's body shape (datasetBodyShape); -1: the scene's
  int motion_frames = 150, seeds = 3;
  double noise_um = 10.0;
  bool halved_step = true;
  /// Other solver settings, "SxI" (substeps x sweeps): each run's distance to the truth, beside its time.
  std::vector<std::string> settings;
};

/// "SxI" as (substeps, sweeps); InputError naming it otherwise.
std::pair<int, int> parseSetting(const std::string& text) {
  std::istringstream in(text);
  int substeps = 0, sweeps = 0;
  char x = 0;
  if (!(in >> substeps >> x >> sweeps) || x != 'x' || !in.eof() || substeps < 1 || sweeps < 1) {
    throw InputError("bench truth: --setting " + text + ": expected SxI, substeps x sweeps (2x10)");
  }
  return {substeps, sweeps};
}

void benchTruth(const BenchTruthOptions& o) {
  if (o.seeds < 1 || o.motion_frames < 1 || !(o.noise_um > 0)) {
    throw InputError("bench truth: --seeds and --motion-frames must be at least 1, --noise-um positive");
  }
  for (const std::string& text : o.settings) parseSetting(text);  // refused before hours of simulation
  std::ostringstream csv;
  csv << "scene,motion,body,vertices,motion_frames,substeps,iterations,variant,seed,mean_mm,p99_mm,worst_frame_mm,"
         "ms_per_frame\n";
  for (const std::string& name : o.scenes) {
    SceneConfig base = loadScene(dataDir() + "/config/scenes/" + name + ".yaml", dataDir());
    if (base.kind != SceneKind::kGarment) throw InputError("bench truth: " + name + " is not a garment scene");
    if (!o.motion.empty()) base.motion = o.motion;
    if (o.plan_shape >= 0) base.betas = datasetBodyShape(o.plan_shape);
    for (const std::string& text : o.settings) {
      SolverConfig solver = base.solver;
      std::tie(solver.substeps, solver.stretch_iterations) = parseSetting(text);
      validateSolverConfig(solver);
    }
    const int first = preRollFrames(base), frames = first + o.motion_frames;
    auto run = [&](const SceneConfig& c, const std::string& label, double& ms) {
      Progress progress("bench truth " + name + " " + label, frames);
      const auto t0 = std::chrono::steady_clock::now();
      ClothSequence seq = simulateScene(c, frames, [&](int f, ClothScene&, double) { progress.update(f); });
      progress.finish();
      ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / frames;
      return seq;
    };
    double ms = 0.0;
    const ClothSequence reference = run(base, "reference", ms);
    const std::string motion = base.motion.substr(base.motion.find_last_of('/') + 1);
    const std::string body = o.plan_shape >= 0 ? "plan shape " + std::to_string(o.plan_shape) : "scene's";
    auto row = [&](const SceneConfig& c, const std::string& variant, int seed, const SequenceDistance& a,
                   double row_ms) {
      csv << name << ',' << motion << ',' << body << ',' << reference.rest.V.rows() << ',' << o.motion_frames << ','
          << c.solver.substeps << ',' << c.solver.stretch_iterations << ',' << variant << ',' << seed << ','
          << a.mean_mm << ',' << a.p99_mm << ',' << a.worst_frame_mm << ',' << row_ms << '\n';
    };
    for (int seed = 1; seed <= o.seeds; ++seed) {
      SceneConfig c = base;
      c.start_noise_m = 1e-6 * o.noise_um;
      c.start_noise_seed = static_cast<unsigned>(seed);
      double seed_ms = 0.0;
      const ClothSequence moved = run(c, "seed " + std::to_string(seed), seed_ms);
      const SequenceDistance a = sequenceDistance(reference, moved, first);
      std::printf("%s: start moved by at most %.0f um (seed %d): %.2f mm mean, p99 %.2f mm, worst frame %.2f mm\n",
                  name.c_str(), o.noise_um, seed, a.mean_mm, a.p99_mm, a.worst_frame_mm);
      row(c, "start noise " + std::to_string(static_cast<int>(o.noise_um)) + " um", seed, a, seed_ms);
    }
    if (o.halved_step) {
      SceneConfig c = base;
      c.solver.substeps *= 2;
      double half_ms = 0.0;
      const ClothSequence halved = run(c, "half step", half_ms);
      const SequenceDistance a = sequenceDistance(reference, halved, first);
      std::printf("%s: at half the step (%d substeps): %.2f mm mean, p99 %.2f mm, worst frame %.2f mm\n", name.c_str(),
                  c.solver.substeps, a.mean_mm, a.p99_mm, a.worst_frame_mm);
      row(c, "half step", 0, a, half_ms);
    }
    for (const std::string& text : o.settings) {
      SceneConfig c = base;
      std::tie(c.solver.substeps, c.solver.stretch_iterations) = parseSetting(text);
      validateSolverConfig(c.solver);
      double setting_ms = 0.0;
      const ClothSequence cheaper = run(c, text, setting_ms);
      const SequenceDistance a = sequenceDistance(reference, cheaper, first);
      std::printf("%s: at %d x %d: %.2f mm mean from the truth, p99 %.2f mm, worst frame %.2f mm; %.0f ms a frame\n",
                  name.c_str(), c.solver.substeps, c.solver.stretch_iterations, a.mean_mm, a.p99_mm, a.worst_frame_mm,
                  setting_ms);
      row(c, "another setting", 0, a, setting_ms);
    }
  }
  writeFileAtomically(o.out, [&](std::ostream& out) { out << csv.str(); });
  std::printf("wrote %s\n", o.out.c_str());
}

}  // namespace

Command addBenchTruth(CLI::App& bench) {
  auto o = std::make_shared<BenchTruthOptions>();
  auto* cmd = bench.add_subcommand("truth", "The truth's own floor: a garment run against itself started from a "
                                            "rest garment moved by micrometres, and at half the step");
  cmd->add_option("--scenes", o->scenes, "garment scenes in config/scenes/")->capture_default_str();
  cmd->add_option("--motion", o->motion, "override the scenes' motion (BVH or procedural:<kind>)");
  cmd->add_option("--plan-shape", o->plan_shape, "the training plan's body shape K (-1: the scene's)")
      ->capture_default_str();
  cmd->add_option("--motion-frames", o->motion_frames, "frames compared after the pre-roll")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "noisy starts, seeds 1..N")->capture_default_str();
  cmd->add_option("--noise-um", o->noise_um, "at most this far each start vertex is moved [um]")->capture_default_str();
  cmd->add_flag("!--no-halved-step", o->halved_step, "leave out the run at half the step");
  cmd->add_option("--setting", o->settings, "SxI: also a run at S substeps x I sweeps, its distance to the truth "
                                            "(what a cheaper setting costs), repeatable");
  cmd->add_option("--out", o->out, "output CSV")->capture_default_str();
  return {cmd, [o] { benchTruth(*o); }};
}

}  // namespace gp::cli
