// gp eval: every garment method against physics on the validation sequences of a dataset, at batch 1, in one run:
// error on the original garment's vertices (multi-precision predictions carried back through the division, so the
// division's own representation error counts), time per frame (median and spread over repeats), and the benchmark
// CSV of the design with extra columns after its six.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "commands.h"
#include "garment_prediction/bench/garment_errors.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/bench/mlp_baseline.h"
#include "garment_prediction/bench/nearest_frame_oracle.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

std::string scenePath(const std::string& garment) { return dataDir() + "/config/scenes/" + garment + ".yaml"; }

struct EvalOptions {
  std::string dataset, model, model_sp, mlp, out, body = dataDir() + "/models/mannequin.h5";
  std::vector<std::string> extra_models;  ///< more GCN models, rows named by their file names
  double body_clearance_mm = -1;          ///< >= 0: every GCN also with its projection out of the body
  int repeats = 3, threads = 1, long_frames = 0;
  /// A motion of the user's (BVH path or procedural:<kind>) instead of the validation sequences, its physics
  /// simulated once and kept in the dataset directory.
  std::string motion, joint_map;
  double motion_start_s = 0.0;
  int motion_frames = 200;         ///< after the scene's ramp
  std::vector<double> betas;       ///< the body's shape for --motion (default: the dataset's first shape)
  unsigned motion_seed = 1;        ///< procedural:random's seed
  bool busy_core = false;  ///< also time every method with another thread spinning on one core
  int fast_substeps = 10;  ///< physics_fast: the fastest quality at which the 10k shirt stays on the body
  bool physics = false;
  int truth_every = 1;     ///< --physics: the truth re-simulated on every N-th validation sequence (it costs the most)
  bool training = false;   ///< the training sequences instead (how far the models fit what they learned from)
  bool oracle = false;     ///< also the nearest-frame oracle (nearest_frame_oracle.h)
  int stride = 1;          ///< every stride-th sequence of the split
  double held_out_share = 0;  ///< score only each sequence's held-out block (GcnSequence::heldOutFrom)
  int fine_frames = 40;    ///< SR datasets: fine frames timed
};

struct Row {
  std::string method, sequence;
  int vertices;
  double ms_median, ms_min, ms_max;
  GarmentErrors err;
  int frames;
  double ms_busy = 0;  ///< median with one core busy (0: not measured)
};

/// The sequences a run scores, on the original mesh and on the division's, with the original vertices' regions.
struct EvalData {
  GcnDataset original, mp;
  MultiPrecisionSequence division;
  std::vector<Region> original_labels;  ///< where the division refines, and where it should pay
  double held_out_share = 0;            ///< EvalOptions::held_out_share
  /// The first frame scored of `truth`: its first motion frame, or its held-out block's first.
  int scoredFrom(const GcnSequence& truth) const {
    return held_out_share > 0 ? truth.heldOutFrom(held_out_share) : truth.firstScoredFrame();
  }
};

/// Adds a sequence to both datasets, its physics simulated once (`frames` in all) and kept at DIR/<name>.h5.
void addSimulatedSequence(const EvalOptions& o, const DatasetSequenceSpec& spec, int frames, EvalData& data) {
  const std::string path = o.dataset + "/" + spec.name + ".h5";
  if (!std::filesystem::exists(path)) {
    const SceneConfig base = loadDatasetScene(o.dataset, scenePath(data.original.garment_name), dataDir());
    Progress sim("simulate " + spec.name, frames);
    saveSequence(simulateScene(sceneForSequence(base, spec), frames,
                               [&](int f, const ClothScene&, double) { sim.update(f); }),
                 path);
    sim.finish();
  }
  std::fprintf(stderr, "%s: the physics of %s\n", path.c_str(), spec.motion.c_str());
  data.original.sequences.push_back(loadGcnSequence(path, spec, data.original, data.division));
  data.mp.sequences.push_back(loadGcnSequence(path, spec, data.mp, data.division));
}

EvalData loadEvalData(const EvalOptions& o) {
  GcnDatasetOptions dopt;
  dopt.body_model_path = o.body;
  dopt.split = o.training ? GcnDatasetOptions::Split::kTraining : GcnDatasetOptions::Split::kValidation;
  if (!o.motion.empty()) {
    if (o.training) throw InputError("gp eval: --motion and --training exclude each other");
    dopt.split = GcnDatasetOptions::Split::kNone;
  }
  dopt.stride = o.stride;
  dopt.multiprecision = false;
  std::fprintf(stderr, "loading the %s sequences of %s...\n", o.training ? "training" : "validation", o.dataset.c_str());
  EvalData data;
  data.held_out_share = o.held_out_share;
  data.original = loadGcnDataset(o.dataset, dopt);
  warnUnmarkedSequences(data.original);
  dopt.multiprecision = true;
  data.mp = loadGcnDataset(o.dataset, dopt);
  data.division = loadMultiPrecision(o.dataset + "/division.h5");
  data.original_labels = classifyVertices(data.division.original_degree, data.division.thresholds);
  if (!o.motion.empty()) {
    const DatasetSequenceSpec spec =
        evaluationSequenceSpec(o.motion, o.joint_map, o.motion_start_s, o.motion_frames, o.betas, o.motion_seed);
    const SceneConfig base = loadDatasetScene(o.dataset, scenePath(data.original.garment_name), dataDir());
    addSimulatedSequence(o, spec, preRollFrames(sceneForSequence(base, spec)) + o.motion_frames, data);
  }
  if (o.long_frames > 0) {
    // A long rollout for drift: random motion never trained on.
    DatasetSequenceSpec spec;
    spec.name = "long_random" + std::to_string(o.long_frames);
    spec.motion = "procedural:random";
    spec.procedural.kind = ProceduralKind::kRandom;
    spec.procedural.seed = 201;
    spec.procedural.duration_s = o.long_frames / data.original.fps + 2.0;
    spec.betas = datasetBodyShape(0);
    spec.validation = true;
    addSimulatedSequence(o, spec, o.long_frames, data);
  }
  return data;
}

struct Method {
  std::string name;
  const GcnDataset* data;
  std::shared_ptr<const GcnModel> model;
  std::shared_ptr<const MlpBaseline> mlp;
  double body_clearance_m = -1;
  std::shared_ptr<const NearestFrameOracle> oracle;
};

/// Skinning, then each model the options name, each on the mesh it was trained on.
std::vector<Method> evalMethods(const EvalOptions& o, const EvalData& data) {
  const GcnDataset &original = data.original, &mp = data.mp;
  std::vector<Method> methods;
  methods.push_back({"skinning", &original, nullptr, nullptr});
  auto addModel = [&](const std::string& name, const std::string& path) {
    auto m = std::make_shared<const GcnModel>(loadGcnModel(path));
    const bool on_mp = m->garment_rest.V.rows() == mp.garment.V.rows() && m->garment_rest.F == mp.garment.F;
    const bool on_original =
        m->garment_rest.V.rows() == original.garment.V.rows() && m->garment_rest.F == original.garment.F;
    if (!on_mp && !on_original) {
      throw InputError(path + ": model of " + std::to_string(m->garment_rest.V.rows()) +
                       " vertices matches neither the dataset's multi-precision mesh (" +
                       std::to_string(mp.garment.V.rows()) + ") nor its original mesh (" +
                       std::to_string(original.garment.V.rows()) + ")");
    }
    if (o.body_clearance_mm >= 0) {
      methods.push_back({name + "_projected", on_mp ? &mp : &original, m, nullptr, 1e-3 * o.body_clearance_mm});
    }
    methods.push_back({name, on_mp ? &mp : &original, std::move(m), nullptr});
  };
  if (!o.model.empty()) addModel("gcn", o.model);
  if (!o.model_sp.empty()) addModel("gcn_single_precision", o.model_sp);
  for (const std::string& path : o.extra_models) addModel(std::filesystem::path(path).stem().string(), path);
  if (!o.mlp.empty()) {
    auto mlp = std::make_shared<const MlpBaseline>(MlpBaseline::load(o.mlp));
    if (mlp->numVertices() != original.garment.V.rows()) {
      throw InputError(o.mlp + ": MLP of " + std::to_string(mlp->numVertices()) + " vertices, the dataset's garment has " +
                       std::to_string(original.garment.V.rows()));
    }
    methods.push_back({"mlp_tailornet", &original, nullptr, std::move(mlp)});
  }
  if (o.oracle) {
    std::fprintf(stderr, "the nearest-frame oracle: reading the training sequences...\n");
    auto oracle = std::make_shared<const NearestFrameOracle>(loadNearestFrameOracle(o.dataset, original, data.division));
    std::fprintf(stderr, "the nearest-frame oracle: %d training frames\n", oracle->numFrames());
    methods.push_back({"oracle_nearest_frame", &original, nullptr, nullptr, -1, std::move(oracle)});
  }
  return methods;
}

/// pred (frames 1.. of the truth, on the original mesh) scored against the truth.
GarmentErrors scored(const std::vector<MatrixX3fR>& pred, const GcnSequence& truth, const EvalData& data) {
  SmplBody body(data.original.body_model);
  body.setShape(truth.spec.betas);
  const size_t skip = data.scoredFrom(truth) - 1;
  GarmentErrors e = garmentErrors(pred, truth.physics, 1, skip, data.original_labels);
  addPenetration(pred, truth.poses, 1, skip, body, e);
  e.strain_error_pct = strainErrorPct(pred, truth.physics, 1, skip, data.original.garment);
  addSelfIntersections(pred, skip, data.original.garment, e);
  return e;
}

/// The ground truth's own cost (re-simulated with the dataset's solver setting: it must reproduce the stored truth)
/// and the fast quality's error (the live quality garment.launch runs, XPBD at 4 sweeps, at fewer substeps).
void addPhysicsRows(const EvalOptions& o, const EvalData& data, std::vector<Row>& rows) {
  const GcnDataset& original = data.original;
  const SceneConfig base = loadScene(scenePath(original.garment_name), dataDir());
  const SceneConfig truth_base = loadDatasetScene(o.dataset, scenePath(original.garment_name), dataDir());
  int index = -1;
  for (const GcnSequence& truth : original.sequences) {
    if (truth.spec.name.rfind("long_random", 0) == 0) continue;
    const bool resimulated = ++index % o.truth_every == 0;
    for (const bool is_truth : {true, false}) {
      if (is_truth && !resimulated) continue;
      SceneConfig c = sceneForSequence(is_truth ? truth_base : base, truth.spec);
      if (!is_truth) {
        c.solver.method = SolverMethod::kXpbd;
        c.solver.stretch_iterations = 4;
        c.solver.substeps = o.fast_substeps;
      }
      const auto t0 = std::chrono::steady_clock::now();
      const ClothSequence sim = simulateScene(c, truth.frames());
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / truth.frames();
      const std::vector<MatrixX3fR> pred(sim.frames.begin() + 1, sim.frames.end());
      const GarmentErrors e = scored(pred, truth, data);
      const int frames = static_cast<int>(pred.size() - (data.scoredFrom(truth) - 1));
      rows.push_back({is_truth ? "physics_truth" : "physics_fast", truth.spec.name,
                      static_cast<int>(original.garment.V.rows()), ms, ms, ms, e, frames});
      std::fprintf(stderr, "physics %s at %d substeps: %.1f ms/frame, %.2f mm\n", truth.spec.name.c_str(),
                   c.solver.substeps, ms, e.mean_mm);
    }
  }
}

/// One method on one sequence: pose to mesh at batch 1, as a node runs (skinning alone, the MLP, or the GCN started
/// at the first pose, predictSequence), timed over the repeats (and with a core busy), then scored on the original mesh.
Row methodRow(const EvalOptions& o, const EvalData& data, const Method& m, const GcnSequence& truth) {
  SmplBody body(data.original.body_model);
  body.setShape(truth.spec.betas);
  // Set up outside the clock (binding the garment is a one-off).
  GarmentSkinner skinner(body, data.original.garment);
  GcnPredictorConfig config;
  config.threads = o.threads;
  config.body_clearance_m = m.body_clearance_m;
  config.open_limbs = false;  // the sequence's poses are the truth's body, opened already
  std::unique_ptr<GcnPredictor> predictor = m.model ? std::make_unique<GcnPredictor>(m.model, body, config) : nullptr;
  std::vector<MatrixX3fR> pred(truth.frames() - 1), gcn;
  BodyFrame frame;
  MatrixX3fR residual;
  auto timedRun = [&]() {
    std::vector<double> ms;
    for (int r = 0; r < o.repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      if (predictor) {
        predictSequence(*predictor, truth.poses, gcn);  // garment_node's path (test_garment_node)
      } else {
        for (int t = 1; t < truth.frames(); ++t) {
          if (m.mlp) {
            makeBodyFrame(skinner, truth.poses[t], frame);
            m.mlp->predict(truth.poses[t], residual);
            positionsFromResidual(frame, residual, pred[t - 1]);
          } else if (m.oracle) {
            makeBodyFrame(skinner, truth.poses[t], frame);
            m.oracle->predict(frame, pred[t - 1]);
          } else {
            skinner.skin(truth.poses[t], body.skeleton(truth.poses[t]), pred[t - 1]);
          }
        }
      }
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
                   std::max<size_t>(1, pred.size()));
    }
    std::sort(ms.begin(), ms.end());
    return ms;
  };
  double ms_busy = 0;
  if (o.busy_core) withOneCoreBusy(true, [&] { ms_busy = timedRun()[o.repeats / 2]; });
  const std::vector<double> ms = timedRun();
  if (predictor) std::move(gcn.begin() + 1, gcn.end(), pred.begin());  // frames 1.. (frame 0 is the start)
  if (m.data == &data.mp) {
    for (MatrixX3fR& X : pred) {
      MatrixX3fR back;
      data.division.original_from_mp.apply(X, back);
      X = back;
    }
  }
  const int frames = static_cast<int>(pred.size() - (data.scoredFrom(truth) - 1));
  return {m.name, truth.spec.name, static_cast<int>(m.data->garment.V.rows()), ms[ms.size() / 2], ms.front(),
          ms.back(), scored(pred, truth, data), frames, ms_busy};
}

/// The rows printed, and as the benchmark CSV to o.out (if named).
void writeRows(const EvalOptions& o, const std::string& garment, const std::vector<Row>& rows) {
  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm,p99_error_mm,worst_frame_mean_mm,ms_min,ms_max,"
         "inside_pct,inside_depth_mm,strain_error_pct,error_at_100_mm,error_at_end_mm,frames,ms_one_core_busy,"
         "high_region_error_mm,error_first_tenth_mm,error_last_tenth_mm,self_pairs_mean,self_pairs_max\n";
  std::printf("%-22s %-22s %8s %9s %9s %9s %9s %11s %8s %9s %8s %9s %9s\n", "method", "sequence", "vertices",
              "ms/frame", "mean_mm", "p99_mm", "max_mm", "worst_frame", "inside%", "depth_mm", "strain%", "at100_mm",
              "at_end_mm");
  for (const Row& r : rows) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s,%s/%s,%d,%.4f,%.3f,%.3f,%.3f,%.3f,%.4f,%.4f,%.3f,%.2f,%.3f,%.3f,%.3f,%d,%.4f,%.3f,%.3f,%.3f,%.1f,%.0f\n",
                  r.method.c_str(), garment.c_str(), r.sequence.c_str(), r.vertices, r.ms_median, r.err.mean_mm,
                  r.err.max_mm, r.err.p99_mm, r.err.worst_frame_mm, r.ms_min, r.ms_max, r.err.inside_pct,
                  r.err.inside_depth_mm, r.err.strain_error_pct, r.err.at_100_mm, r.err.at_end_mm, r.frames,
                  r.ms_busy, r.err.high_mm, r.err.first_tenth_mm, r.err.last_tenth_mm, r.err.self_pairs_mean,
                  r.err.self_pairs_max);
    csv << line;
    std::printf("%-22s %-22s %8d %9.3f %9.2f %9.2f %9.2f %11.2f %8.2f %9.1f %8.2f %9.2f %9.2f\n", r.method.c_str(),
                r.sequence.c_str(), r.vertices, r.ms_median, r.err.mean_mm, r.err.p99_mm, r.err.max_mm,
                r.err.worst_frame_mm, r.err.inside_pct, r.err.inside_depth_mm, r.err.strain_error_pct,
                r.err.at_100_mm, r.err.at_end_mm);
  }
  if (!o.out.empty()) writeBench(o.out, csv.str());
}

void runEval(const EvalOptions& o) {
  const EvalData data = loadEvalData(o);
  const std::vector<Method> methods = evalMethods(o, data);
  std::vector<Row> rows;
  if (o.physics) addPhysicsRows(o, data, rows);
  Progress progress("eval", static_cast<long>(methods.size() * data.original.sequences.size()));
  long done = 0;
  for (const GcnSequence& truth : data.original.sequences) {
    for (const Method& m : methods) {
      rows.push_back(methodRow(o, data, m, truth));
      progress.update(++done);
    }
  }
  progress.finish();
  writeRows(o, data.original.garment_name, rows);
}

}  // namespace

Command addEvalGcn(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto* cmd = app.add_subcommand("eval", "Every method against physics on a dataset's validation sequences: a garment dataset's "
                                 "(skinning, GCNs, MLP, physics) or an SR dataset's (coarse physics, Loop, bicubic, SR "
                                 "models)");
  cmd->add_option("--dataset", o->dataset, "dataset directory (gp dataset)")->required();
  cmd->add_option("--model", o->model, "GCN model on the multi-precision mesh");
  cmd->add_option("--model-single-precision", o->model_sp, "GCN model on the original mesh");
  cmd->add_option("--mlp", o->mlp, "TailorNet-style MLP baseline (gp train-mlp)");
  cmd->add_option("--extra-model", o->extra_models, "more GCN models (rows named by file name), repeatable");
  cmd->add_option("--body-clearance", o->body_clearance_mm,
                  "also run every GCN with its projection out of the body at this clearance [mm] (rows <name>_projected)");
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  cmd->add_option("--repeats", o->repeats, "timed repeats per method and sequence")->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", o->threads, "threads of the fused pass")->capture_default_str();
  cmd->add_option("--long-frames", o->long_frames,
                  "also a rollout of this many frames of random motion (physics simulated once, kept in the dataset)")
      ->capture_default_str();
  cmd->add_flag("--busy-core", o->busy_core, "also time each method with another thread spinning on one core");
  cmd->add_flag("--physics", o->physics, "also physics at truth quality (re-simulated) and at --fast-substeps");
  cmd->add_option("--truth-every", o->truth_every, "--physics: re-simulate the truth on every N-th sequence only (the "
                  "fast quality runs on all)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_flag("--oracle", o->oracle, "also the nearest-frame oracle: each frame given the residual of the training "
                "frame nearest by joint positions, on the nearest training body (rows oracle_nearest_frame)");
  cmd->add_option("--stride", o->stride, "every N-th sequence of the split (--training: a quicker fit than all the "
                  "training sequences)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--held-out-share", o->held_out_share,
                  "score only the last share of each sequence (with --training and a model trained with the same "
                  "--held-out-share: the paper's protocol)")->capture_default_str()->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("--training", o->training, "garment datasets: on the training sequences instead (the fit, not the "
                "generalization)");
  cmd->add_option("--motion", o->motion,
                  "instead of the validation sequences, this motion (a BVH, or procedural:walk|arm_raise|random); its "
                  "physics is simulated once and kept in the dataset directory");
  cmd->add_option("--joint-map", o->joint_map, "--motion: the BVH's joint map (a file in config/joint_maps or a path)");
  cmd->add_option("--motion-start", o->motion_start_s, "--motion: where in it to start [s]")->capture_default_str();
  cmd->add_option("--motion-frames", o->motion_frames, "--motion: frames after the pre-roll (30 Hz)")
      ->capture_default_str()->check(CLI::Range(10, 100000));
  cmd->add_option("--betas", o->betas, "--motion: the body's shape, up to 10 betas (default: the dataset's first shape)")
      ->delimiter(',');
  cmd->add_option("--motion-seed", o->motion_seed, "--motion procedural:random: its seed")->capture_default_str();
  cmd->add_option("--fast-substeps", o->fast_substeps, "physics_fast substeps")->capture_default_str();
  cmd->add_option("--out", o->out, "benchmark CSV");
  cmd->add_option("--fine-frames", o->fine_frames, "SR datasets: fine frames timed")->capture_default_str();
  return {cmd, [o] {
            if (isSrDataset(o->dataset)) {
              if (o->model.empty()) throw InputError("gp eval: an SR dataset needs --model (an SR model)");
              std::vector<std::string> models{o->model};
              models.insert(models.end(), o->extra_models.begin(), o->extra_models.end());
              runEvalSr(o->dataset, models, o->threads, o->busy_core, o->fine_frames, o->out);
            } else {
              runEval(*o);
            }
          }};
}

}  // namespace gp::cli
