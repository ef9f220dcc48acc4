// gp dataset: physics sequences of a garment over the dataset plan, resumable, and the garment's division.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/dataset/sr_dataset.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {

/// gp dataset --scene (dataset_sr.cpp).
void runSrDataset(const std::string& scene_name, const std::string& out, SrDatasetConfig config);

namespace {

struct DatasetOptions {
  std::string garment, scene, out;
  SrDatasetConfig sr;
  GarmentDatasetConfig config;
  std::vector<std::string> only;
  /// --shard K/N: the plan entries whose index is K modulo N (processes side by side; no division).
  std::string shard;
  /// --garment: the truth's solver instead of the scene's (all unset: the scene's).
  std::string method;
  int substeps = 0, stretch_iterations = 0;
  bool hold_pinched = false;
  int threads = 0;  ///< the solver's threads at most, fixed (0: the scene's, adapting to the load)
};

void runDataset(const DatasetOptions& o) {
  namespace fs = std::filesystem;
  const std::string scene_path = dataDir() + "/config/scenes/" + o.garment + ".yaml";
  if (!fs::exists(scene_path)) throw InputError("--garment " + o.garment + ": no scene file " + scene_path);
  SceneConfig base = loadScene(scene_path, dataDir());
  if (base.kind != SceneKind::kGarment) throw InputError("--garment " + o.garment + ": not a garment scene");
  if (!o.method.empty()) base.solver.method = parseSolverMethod(o.method);
  if (o.substeps > 0) base.solver.substeps = o.substeps;
  if (o.stretch_iterations > 0) base.solver.stretch_iterations = o.stretch_iterations;
  if (o.hold_pinched) base.solver.vbd.hold_pinched = base.solver.newton.hold_pinched = true;
  if (o.threads > 0) base.solver.threads = o.threads, base.solver.adapt_threads = false;
  validateSolverConfig(base.solver);
  fs::create_directories(o.out);
  // Every sequence of a dataset comes from one solver setting: a resumed run with another is refused (the
  // sequences also carry their scene, with the solver, in their scene_yaml attribute).
  const std::string solver_path = o.out + "/solver.yaml";
  if (fs::exists(solver_path)) {
    SolverConfig recorded = base.solver;
    readSolverSetting(solver_path, recorded);
    if (solverSettingYaml(recorded) != solverSettingYaml(base.solver)) {
      throw InputError(o.out + " was simulated with another solver setting (" + solver_path + "):\n" +
                       solverSettingYaml(recorded) + "this run asks for\n" + solverSettingYaml(base.solver) +
                       "give another --out, or the same settings");
    }
  } else {
    writeFileAtomically(solver_path, [&](std::ostream& out) { out << solverSettingYaml(base.solver); });
  }
  // The plan is written once: a resumed run keeps the plan it started with.
  const std::string plan_path = o.out + "/plan.yaml";
  std::vector<DatasetSequenceSpec> plan;
  if (fs::exists(plan_path)) {
    plan = loadPlan(plan_path);
  } else {
    plan = defaultDatasetPlan(o.config);
    writeFileAtomically(plan_path, [&](std::ostream& out) { out << planYaml(plan); });
  }
  const int ramp_frames = preRollFrames(base);
  const int frames = ramp_frames + o.config.motion_frames;
  int shard = 0, shards = 1;
  if (!o.shard.empty()) {
    char slash = 0;
    std::istringstream in(o.shard);
    if (!(in >> shard >> slash >> shards) || slash != '/' || !in.eof() || shards < 1 || shard < 0 || shard >= shards) {
      throw InputError("--shard " + o.shard + ": expected K/N with 0 <= K < N");
    }
  }
  std::vector<const DatasetSequenceSpec*> todo;
  for (size_t k = 0; k < plan.size(); ++k) {
    const DatasetSequenceSpec& s = plan[k];
    const bool wanted = (o.only.empty() || std::find(o.only.begin(), o.only.end(), s.name) != o.only.end()) &&
                        static_cast<int>(k % shards) == shard;
    if (wanted && !fs::exists(o.out + "/" + s.name + ".h5")) todo.push_back(&s);
  }
  std::printf("%s: %zu sequences in the plan, %zu to simulate (%d frames each: %d pre-roll + %d motion; %s, %d substeps "
              "x %d iterations%s)\n",
              o.out.c_str(), plan.size(), todo.size(), frames, ramp_frames, o.config.motion_frames,
              solverMethodName(base.solver.method), base.solver.substeps, base.solver.stretch_iterations,
              holdsPinched(base.solver) ? ", held where pinched" : "");
  const auto t0 = std::chrono::steady_clock::now();
  Progress progress("dataset " + o.garment, static_cast<long>(todo.size()) * frames);
  long done = 0;
  for (const DatasetSequenceSpec* s : todo) {
    ClothSequence seq = simulateScene(sceneForSequence(base, *s), frames,
                                      [&](int f, const ClothScene&, double) { progress.update(done + f); });
    done += frames;
    saveSequence(seq, o.out + "/" + s->name + ".h5");
  }
  progress.finish();
  const double sim_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string division_path = o.out + "/division.h5";
  if (!fs::exists(division_path) && o.only.empty() && o.shard.empty()) {
    std::vector<ClothSequence> training;
    for (const DatasetSequenceSpec& s : plan) {
      if (!s.validation) training.push_back(loadSequence(o.out + "/" + s.name + ".h5"));
    }
    // Said before it starts: the simulation's "done" above is not the dataset's (the division takes minutes).
    std::printf("%s: building the division from %zu training sequences (%d frames drawn)...\n", division_path.c_str(),
                training.size(), o.config.division_samples);
    std::fflush(stdout);
    MultiPrecisionReport r;
    const TriangleMesh garment = loadMesh(base.garment_path);
    MultiPrecisionSequence mp = divideGarment(garment, training, ramp_frames, o.config, &r);
    mp.source_sequence = o.out + " (training sequences)";
    saveMultiPrecision(mp, division_path);
    std::printf("%s: %d -> %d vertices (low %d, medium %d, high %d original vertices; t_low %.4f, t_high %.4f), "
                "representation error mean %.3f mm, max %.2f mm over %d sampled frames\n",
                division_path.c_str(), static_cast<int>(garment.V.rows()),
                static_cast<int>(mp.sequence.rest.V.rows()), r.low, r.medium, r.high, mp.thresholds.t_low,
                mp.thresholds.t_high, 1000.0 * r.mean_error_m, 1000.0 * r.max_error_m, o.config.division_samples);
  }
  std::printf("simulated %zu sequences (%ld frames) in %.0f s\n", todo.size(), done, sim_s);
}

}  // namespace

Command addDataset(CLI::App& app) {
  auto o = std::make_shared<DatasetOptions>();
  auto* cmd = app.add_subcommand("dataset",
                                 "Physics sequences over a training/validation plan (resumable: existing sequences are "
                                 "kept): a garment's, then its multi-precision division (--garment); or a grid scene's "
                                 "coarse and fine pairs for super-resolution (--scene)");
  auto* garment = cmd->add_option("--garment", o->garment, "garment scene: long_sleeves | short_sleeves | trousers");
  auto* scene = cmd->add_option("--scene", o->scene, "grid scene: flag | cloth_ball | ball_through_cloth");
  garment->excludes(scene);
  cmd->add_option("--coarse-grid", o->sr.coarse_grid, "--scene: coarse N x N")->capture_default_str();
  cmd->add_option("--fine-grid", o->sr.fine_grid, "--scene: fine N x N")->capture_default_str();
  cmd->add_option("--coarse-substeps", o->sr.coarse_substeps, "--scene: the real-time coarse run's substeps")
      ->capture_default_str();
  cmd->add_option("--fine-substeps", o->sr.fine_substeps, "--scene: the fine truth's substeps")->capture_default_str();
  cmd->add_option("--sequences", o->sr.sequences, "--scene: plan entries")->capture_default_str();
  cmd->add_option("--validation", o->sr.validation, "--scene: of them held out")->capture_default_str();
  cmd->add_option("--sr-frames", o->sr.frames, "--scene: frames per sequence (30 Hz)")->capture_default_str();
  cmd->add_option("--out", o->out, "dataset directory")->required();
  cmd->add_option("--frames", o->config.motion_frames, "frames per sequence after the ramp (30 Hz)")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--division-samples", o->config.division_samples, "P frames for the division")
      ->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--high-fraction", o->config.division.high_fraction, "share of vertices labelled high")
      ->capture_default_str();
  cmd->add_option("--low-fraction", o->config.division.low_fraction, "share of vertices labelled low")
      ->capture_default_str();
  cmd->add_option("--only", o->only, "simulate only these plan entries (no division)");
  cmd->add_option("--shard", o->shard, "K/N: simulate only the plan entries whose index is K modulo N (no division; "
                                       "N processes side by side, then one without it for the division)");
  cmd->add_option("--method", o->method, "--garment: the truth's solver instead of the scene's (xpbd, vbd, ...)");
  cmd->add_option("--substeps", o->substeps, "--garment: the truth's substeps instead of the scene's");
  cmd->add_option("--stretch-iterations", o->stretch_iterations, "--garment: its sweeps per substep instead of the scene's");
  cmd->add_flag("--hold-pinched", o->hold_pinched, "--garment: cloth pinched between body parts moves with them");
  cmd->add_option("--threads", o->threads, "--garment: the solver on this many threads, fixed (the sequences do not "
                                           "depend on it; 1 for processes side by side)")->check(CLI::PositiveNumber);
  return {cmd, [o] {
            if (!o->scene.empty()) {
              runSrDataset(o->scene, o->out, o->sr);
            } else if (!o->garment.empty()) {
              runDataset(*o);
            } else {
              throw InputError("gp dataset: give --garment or --scene");
            }
          }};
}

}  // namespace gp::cli
