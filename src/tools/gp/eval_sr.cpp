// gp eval on an SR dataset: every free-cloth method against the fine physics on the validation sequences (the
// paper's Tables 4 and 5): mean and max vertex error [mm], and the time per frame split into coarse simulation,
// sampling, prediction and reconstruction, idle and with one core busy.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/multiprecision/adaptive_loop.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/sr/sr_predictor.h"
#include "garment_prediction/core/learn/sr/sr_trainer.h"
#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct Row {
  std::string method;
  int vertices = 0;
  ImageErrors err;
  double sim_ms = 0, sampling_ms = 0, prediction_ms = 0, reconstruction_ms = 0, busy_ms = 0;
  double total() const { return sim_ms + sampling_ms + prediction_ms + reconstruction_ms; }
};

std::string fileStem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

/// Median time per frame of a scene's run [ms]; with `tracking` the fine run tracks the given coarse frames.
double timeSimulation(const SceneConfig& scene, int frames, const std::vector<std::vector<float>>* coarse_images,
                      const SrDatasetConfig& dc) {
  ClothScene s(scene);
  std::unique_ptr<SrTracking> tracking;
  if (coarse_images) {
    tracking = std::make_unique<SrTracking>(makeSrTracking(dc.coarse_grid, dc.fine_grid));
    s.solver().setTracking(tracking->windows);
  }
  std::vector<double> ms;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = Clock::now();
    if (tracking) {
      const MatrixX3fR C = imageVertices((*coarse_images)[f], dc.coarse_grid);
      s.solver().setTrackingTargets(tracking->targets(C.cast<double>()));
    }
    s.step();
    ms.push_back(msSince(t0));
  }
  return median(ms);
}

/// An SR dataset's validation sequences, its grids, and the frames every method is scored on.
struct SrValidation {
  const SrData& data;
  std::vector<const SrSequenceImages*> sequences;
  int nc = 0, nf = 0;
  int window_frames = 5;
  TriangleMesh coarse_grid;
  /// Errors are compared on the frames every method predicts: those where the widest centred window is full.
  std::pair<int, int> scored(int T) const { return {window_frames / 2, T - 1 - window_frames / 2}; }
};

/// Median times per frame of the first validation sequence's scene [ms]: coarse free, fine tracking the coarse
/// frames, fine free; idle, and with a core busy if asked (else 0).
struct SimulationTimes {
  double coarse = 0, fine = 0, free = 0, coarse_busy = 0, fine_busy = 0, free_busy = 0;
};

SimulationTimes timeSimulations(const std::string& dataset, const SrValidation& v, int sim_frames, bool busy_core) {
  const SrDatasetConfig& dc = v.data.config;
  const std::string scene_path = dataDir() + "/config/scenes/" + v.data.scene + ".yaml";
  const SceneConfig base = loadScene(scene_path, dataDir());
  std::vector<SrSequenceSpec> plan;
  SrDatasetConfig plan_config;
  loadSrPlan(dataset + "/plan.yaml", plan_config, plan);
  const SrSequenceSpec* spec = nullptr;
  for (const SrSequenceSpec& s : plan) {
    if (s.name == v.sequences.front()->name) spec = &s;
  }
  const SceneConfig coarse_scene = srSceneForSequence(base, *spec, v.nc, dc.coarse_substeps);
  const SceneConfig fine_scene = srSceneForSequence(base, *spec, v.nf, dc.fine_substeps);
  const int T0 = static_cast<int>(v.sequences.front()->coarse.size());
  const int fine_frames = std::min(sim_frames, T0);
  std::printf("timing the simulations (%d coarse frames, %d fine frames)...\n", T0, fine_frames);
  SimulationTimes t;
  const auto* coarse = &v.sequences.front()->coarse;
  t.coarse = timeSimulation(coarse_scene, T0, nullptr, dc);
  t.fine = timeSimulation(fine_scene, fine_frames, coarse, dc);
  t.free = timeSimulation(fine_scene, fine_frames, nullptr, dc);
  if (busy_core) {
    withOneCoreBusy(true, [&] {
      t.coarse_busy = timeSimulation(coarse_scene, T0, nullptr, dc);
      t.fine_busy = timeSimulation(fine_scene, fine_frames, coarse, dc);
      t.free_busy = timeSimulation(fine_scene, fine_frames, nullptr, dc);
    });
  }
  return t;
}

/// The fine physics (the truth, 0 mm) and the fine physics without tracking.
void addPhysicsRows(const SrValidation& v, const SimulationTimes& t, std::vector<Row>& rows) {
  Row truth{"physics_fine", v.nf * v.nf};
  truth.sim_ms = t.fine;
  truth.busy_ms = t.fine_busy;
  truth.err.pixels = 1;
  rows.push_back(truth);
  Row free_row{"physics_fine_free", v.nf * v.nf};
  free_row.sim_ms = t.free;
  free_row.busy_ms = t.free_busy;
  for (const SrSequenceImages* s : v.sequences) {
    const auto [a, b] = v.scored(static_cast<int>(s->fine.size()));
    for (int f = a; f <= b && !s->fine_free.empty(); ++f) free_row.err.add(s->fine_free[f], s->fine[f]);
  }
  if (free_row.err.pixels > 0) rows.push_back(free_row);
}

/// Coarse physics, linear between its vertices; Loop twice; bicubic on the coarse image.
void addInterpolationRows(const SrValidation& v, const SimulationTimes& t, bool busy_core, std::vector<Row>& rows) {
  const int nc = v.nc, nf = v.nf;
  const GeometryImageSampler coarse_at_fine = makeImageSampler(gridUv(nc, nc), v.coarse_grid.F, nf);
  // Loop: refined twice over every face (Loop's vertex mask on), its points placed in uv by the same masks.
  TriangleMesh uv_mesh{MatrixX3dR::Zero(nc * nc, 3), v.coarse_grid.F};
  uv_mesh.V.leftCols(2) = gridUv(nc, nc);
  LoopConfig loop_config;
  loop_config.smooth_original_vertices = true;
  const RefinedMesh once = refineLoopRedGreen(uv_mesh, buildTopology(uv_mesh.F, nc * nc),
                                              std::vector<char>(uv_mesh.F.rows(), 1), loop_config);
  const RefinedMesh twice =
      refineLoopRedGreen(once.mesh, buildTopology(once.mesh.F, static_cast<int>(once.mesh.V.rows())),
                         std::vector<char>(once.mesh.F.rows(), 1), loop_config);
  MatrixX2dR loop_uv = twice.mesh.V.leftCols(2);
  loop_uv = loop_uv.cwiseMax(0.0).cwiseMin(1.0);
  const GeometryImageSampler loop_at_fine = makeImageSampler(loop_uv, twice.mesh.F, nf);
  Row coarse_row{"physics_coarse", nf * nf}, loop_row{"loop_subdivision", nf * nf}, bicubic_row{"bicubic", nf * nf};
  std::vector<double> coarse_sample_ms, loop_ms, bicubic_ms;
  std::vector<float> img;
  MatrixX3fR L1, L2;
  for (const SrSequenceImages* s : v.sequences) {
    const auto [a, b] = v.scored(static_cast<int>(s->fine.size()));
    for (int f = a; f <= b; ++f) {
      const MatrixX3fR C = imageVertices(s->coarse[f], nc);
      auto t0 = Clock::now();
      sampleImage(coarse_at_fine, C, img);
      coarse_sample_ms.push_back(msSince(t0));
      coarse_row.err.add(img, s->fine[f]);
      t0 = Clock::now();
      once.from_source.apply(C, L1);
      twice.from_source.apply(L1, L2);
      sampleImage(loop_at_fine, L2, img);
      loop_ms.push_back(msSince(t0));
      loop_row.err.add(img, s->fine[f]);
      t0 = Clock::now();
      upsampleBicubic(s->coarse[f], nc, nf / nc, img);
      bicubic_ms.push_back(msSince(t0));
      bicubic_row.err.add(img, s->fine[f]);
    }
  }
  coarse_row.sim_ms = loop_row.sim_ms = bicubic_row.sim_ms = t.coarse;
  coarse_row.sampling_ms = median(coarse_sample_ms);
  loop_row.reconstruction_ms = median(loop_ms);
  bicubic_row.prediction_ms = median(bicubic_ms);
  for (Row* r : {&coarse_row, &loop_row, &bicubic_row}) {
    // Post-processing is single-threaded and tiny: the busy core shows in the simulation only.
    if (busy_core) r->busy_ms = t.coarse_busy + (r->total() - r->sim_ms);
    rows.push_back(*r);
  }
}

/// A model streamed frame by frame through the predictor the node holds (with `smooth` smoothing iterations), on
/// every validation sequence; with a core busy, on the first.
Row networkRow(const SrValidation& v, const std::string& model, const std::string& name, int smooth, int threads,
               bool busy_core, const SimulationTimes& t, Progress& progress, long& done) {
  const int nc = v.nc, nf = v.nf;
  Row r{smooth ? name + "_smoothed" : name, nf * nf};
  std::vector<double> sampling, prediction, reconstruction;
  SrPredictorConfig pc;
  pc.threads = threads;
  pc.smoothing.iterations = smooth;
  for (const SrSequenceImages* s : v.sequences) {
    SrPredictor predictor(SrModel::load(model), pc);
    const int lag = predictor.model().config().frames - 1 - predictor.model().referenceFrame();
    const auto [a, b] = v.scored(static_cast<int>(s->fine.size()));
    for (int k = 0; k < static_cast<int>(s->coarse.size()); ++k) {
      const MatrixX3fR C = imageVertices(s->coarse[k], nc);
      if (predictor.push(C, v.coarse_grid.F, k * int64_t{33'333'333}) != SrPredictor::Outcome::kPredicted) continue;
      const int f = k - lag;
      if (f < a || f > b) continue;
      sampling.push_back(predictor.timings().sampling_ms);
      prediction.push_back(predictor.timings().prediction_ms);
      reconstruction.push_back(predictor.timings().reconstruction_ms);
      std::vector<float> pred(3 * nf * nf);
      const MatrixX3fR& V = predictor.fineVertices();
      for (int p = 0; p < nf * nf; ++p) {
        for (int c = 0; c < 3; ++c) pred[c * nf * nf + p] = V(p, c);
      }
      r.err.add(pred, s->fine[f]);
    }
    progress.update(++done);
  }
  r.sim_ms = t.coarse;
  r.sampling_ms = median(sampling);
  r.prediction_ms = median(prediction);
  r.reconstruction_ms = median(reconstruction);
  if (busy_core) {
    // The same stream on the first validation sequence with a core busy.
    std::vector<double> ms;
    withOneCoreBusy(true, [&] {
      SrPredictor predictor(SrModel::load(model), pc);
      for (int k = 0; k < static_cast<int>(v.sequences.front()->coarse.size()); ++k) {
        const MatrixX3fR C = imageVertices(v.sequences.front()->coarse[k], nc);
        const auto t0 = Clock::now();
        if (predictor.push(C, v.coarse_grid.F, k * int64_t{33'333'333}) == SrPredictor::Outcome::kPredicted) {
          ms.push_back(msSince(t0));
        }
      }
    });
    r.busy_ms = t.coarse_busy + median(ms);
  }
  return r;
}

/// The rows printed, and written as gp eval's SR CSV to `out` (if not empty).
void writeRows(const std::vector<Row>& rows, const std::string& scene, double free_ms, const std::string& out) {
  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm,busy_ms_per_frame,coarse_sim_ms,sampling_ms,"
         "prediction_ms,reconstruction_ms,speedup\n";
  std::printf("%-28s %8s %9s %9s %9s %9s %8s %8s %8s %8s %8s\n", "method", "vertices", "ms/frame", "mean mm", "max mm",
              "busy ms", "sim", "sample", "predict", "recon", "speedup");
  for (const Row& r : rows) {
    // Against the fine simulation one would run instead (free, truth quality); tracking is the datasets' cost only.
    const double speedup = r.total() > 0 ? free_ms / r.total() : 0.0;
    char line[512];
    std::snprintf(line, sizeof line, "%s,%s,%d,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.2f\n", r.method.c_str(),
                  scene.c_str(), r.vertices, r.total(), r.err.mean_mm, r.err.max_mm, r.busy_ms, r.sim_ms,
                  r.sampling_ms, r.prediction_ms, r.reconstruction_ms, speedup);
    csv << line;
    std::printf("%-28s %8d %9.3f %9.3f %9.2f %9.3f %8.3f %8.3f %8.3f %8.3f %8.2f\n", r.method.c_str(), r.vertices,
                r.total(), r.err.mean_mm, r.err.max_mm, r.busy_ms, r.sim_ms, r.sampling_ms, r.prediction_ms,
                r.reconstruction_ms, speedup);
  }
  if (!out.empty()) writeBench(out, csv.str());
}

}  // namespace

bool isSrDataset(const std::string& dir) {
  std::ifstream in(dir + "/plan.yaml");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("coarse_grid:", 0) == 0) return true;
  }
  return false;
}

void runEvalSr(const std::string& dataset, const std::vector<std::string>& models, int threads, bool busy_core,
               int sim_frames, const std::string& out) {
  const SrData data = loadSrData(dataset);
  SrValidation v{data};
  v.nc = data.config.coarse_grid;
  v.nf = data.config.fine_grid;
  for (const SrSequenceImages& s : data.sequences) {
    if (s.validation) v.sequences.push_back(&s);
  }
  if (v.sequences.empty()) throw InputError(dataset + ": no validation sequences");
  for (const std::string& m : models) {
    const SrModel model = SrModel::load(m);
    if (model.coarseSide() != v.nc || model.fineSide() != v.nf) {
      throw InputError(m + ": made for " + std::to_string(model.coarseSide()) + " -> " +
                       std::to_string(model.fineSide()) + ", the dataset is " + std::to_string(v.nc) + " -> " +
                       std::to_string(v.nf));
    }
    if (&m == &models.front()) v.window_frames = model.config().frames;
  }
  v.coarse_grid = makeGrid(v.nc, v.nc, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                           Eigen::Vector3d::UnitY());
  const SimulationTimes t = timeSimulations(dataset, v, sim_frames, busy_core);
  std::vector<Row> rows;
  addPhysicsRows(v, t, rows);
  addInterpolationRows(v, t, busy_core, rows);
  Progress progress("eval sr", static_cast<long>(models.size() * v.sequences.size()));
  long done = 0;
  for (size_t m = 0; m < models.size(); ++m) {
    const std::string name = m == 0 ? "sr" : "sr_" + fileStem(models[m]);
    for (int smooth = 0; smooth < (m == 0 ? 2 : 1); ++smooth) {
      rows.push_back(networkRow(v, models[m], name, smooth, threads, busy_core, t, progress, done));
    }
  }
  progress.finish();
  writeRows(rows, data.scene, t.free, out);
}

}  // namespace gp::cli
