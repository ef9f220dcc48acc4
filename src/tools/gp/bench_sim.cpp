// gp bench sim: solver time against error on every scene and resolution, with the Bullet peer.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include "commands.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/bench/bullet_cloth.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct SimRun {
  std::vector<gp::MatrixX3dR> frames;
  double ms_per_frame = 0.0;
  bool finite = true;
  double max_strain = 0.0;
  double max_strain_unheld = 0.0;  ///< worst edge strain outside held (pinched) regions (StepStats::max_stretch_unheld)
  int max_inside = 0, max_pinched = 0;  ///< most vertices inside a collider / pinched in any frame
  int max_deep = 0;                     ///< most vertices deeper than 2 mm inside in any frame (StepStats::num_deep)
  double max_residual_m = 0.0;          ///< largest move in a substep's last iteration (implicit methods)
  /// Averages over the frames: statistics that should not depend on the step even where the motion is chaotic.
  double mean_strain = 0.0, p99_strain = 0.0, kinetic_j = 0.0;
};

/// A solver setting: method, substeps per frame and iterations (stretch sweeps) per substep.
struct Quality {
  gp::SolverMethod method = gp::SolverMethod::kXpbd;
  int substeps = 0;
  int iterations = 0;  ///< 0: the scene's
  bool hold_pinched = false;  ///< VbdConfig and NewtonConfig::hold_pinched (holds cloth caught between body parts)
};

SimRun runScene(gp::SceneConfig config, const Quality& q, int frames) {
  config.solver.method = q.method;
  config.solver.substeps = q.substeps;
  if (q.iterations > 0) config.solver.stretch_iterations = q.iterations;
  config.solver.vbd.hold_pinched = config.solver.newton.hold_pinched = q.hold_pinched;
  gp::ClothScene scene(config);
  SimRun run;
  double seconds = 0.0;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    scene.step();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.frames.push_back(scene.solver().positions());
    run.finite = run.finite && scene.solver().positions().allFinite();
    const gp::StepStats& stats = scene.solver().lastStats();
    run.max_strain = std::max(run.max_strain, stats.max_stretch);
    run.max_strain_unheld = std::max(run.max_strain_unheld, stats.max_stretch_unheld);
    run.max_inside = std::max(run.max_inside, stats.num_inside);
    run.max_pinched = std::max(run.max_pinched, stats.num_pinched);
    run.max_deep = std::max(run.max_deep, stats.num_deep);
    run.max_residual_m = std::max(run.max_residual_m, stats.residual_m);
    run.mean_strain += stats.mean_stretch / frames;
    run.p99_strain += stats.p99_stretch / frames;
    run.kinetic_j += scene.solver().kineticEnergy() / frames;
  }
  run.ms_per_frame = 1000.0 * seconds / frames;
  return run;
}

/// Mean and max vertex distance [mm] between two runs over all frames.
std::pair<double, double> runDistanceMm(const SimRun& a, const SimRun& b) {
  double sum = 0.0, worst = 0.0;
  long n = 0;
  for (size_t f = 0; f < a.frames.size(); ++f) {
    const Eigen::VectorXd d = (a.frames[f] - b.frames[f]).rowwise().norm();
    sum += d.sum();
    worst = std::max(worst, d.maxCoeff());
    n += d.size();
  }
  return {1000.0 * sum / n, 1000.0 * worst};
}

struct BenchSimOptions {
  std::vector<std::string> scenes{"flag", "cloth_ball", "ball_through_cloth", "long_sleeves", "short_sleeves",
                                  "trousers"};
  std::vector<int> resolutions{32, 64, 100, 128};  ///< grid side; garments get about side^2 vertices
  int frames = 30;
  int truth_substeps = 80, fast_substeps = 10;                  ///< grid scenes
  int garment_truth_substeps = 20, garment_fast_substeps = 10;  ///< garment scenes (fast: the lowest that stays on)
  /// Vertex Block Descent beside XPBD, at its own quality (0 substeps: left out); its error column is the change
  /// when its step is halved, and the statistics have its runs.
  int vbd_substeps = 4, vbd_iterations = 20;
  bool vbd_sweep_check = true;  ///< also VBD with 3x the iterations, its distance to VBD (the iterations' error)
  std::string out;
};

void benchSim(const BenchSimOptions& o) {
  const std::vector<int>& resolutions = o.resolutions;
  const int frames = o.frames;
  std::ostringstream csv, stats_csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm\n";
  stats_csv << "method,scene,vertices,substeps,iterations,mean_strain,p99_strain,kinetic_energy_j,max_inside,max_pinched,"
               "max_deeper_2mm,max_residual_mm,max_strain_unheld\n";
  std::printf("%-17s %-18s %9s %13s %14s %13s %10s %7s %8s\n", "method", "scene", "vertices", "ms_per_frame",
              "mean_error_mm", "max_error_mm", "max_strain", "inside", "pinched");
  const std::vector<std::string>& scenes = o.scenes;
  gp::Progress progress("bench sim", static_cast<long>(scenes.size() * resolutions.size()));
  long done = 0;
  // Garments are remade per resolution into this file, removed however the bench ends.
  struct RemovedAtExit {
    std::string path;
    ~RemovedAtExit() { std::remove(path.c_str()); }
  } garment_file{o.out + ".garment.tmp.obj"};
  const std::string& garment_obj = garment_file.path;
  for (const std::string& scene : scenes) {
    for (int r : resolutions) {
      gp::SceneConfig config = gp::loadScene(dataDir() + "/config/scenes/" + scene + ".yaml", dataDir());
      config.grid_x = config.grid_y = r;
      int truth_substeps = o.truth_substeps, fast_substeps = o.fast_substeps;
      if (config.kind == gp::SceneKind::kGarment) {
        // The scene's garment remeshed to about r^2 vertices (remeshToVertexCount depends only on its input; the
        // generator's mesher did not, so the bench's garments changed from run to run).
        gp::saveObj(gp::remeshToVertexCount(gp::loadMesh(config.garment_path), r * r, 5), garment_obj);
        config.garment_path = garment_obj;
        truth_substeps = o.garment_truth_substeps;
        fast_substeps = o.garment_fast_substeps;
      }
      // Truth quality, and its convergence: the same run with half the step.
      const Quality truth_q{gp::SolverMethod::kXpbd, truth_substeps}, finer_q{gp::SolverMethod::kXpbd, 2 * truth_substeps},
          fast_q{gp::SolverMethod::kXpbd, fast_substeps};
      const SimRun truth = runScene(config, truth_q, frames);
      const SimRun finer = runScene(config, finer_q, frames);
      const SimRun fast = runScene(config, fast_q, frames);
      // The same fast run with another process spinning on one core (a ROS system is never idle): bit-identical
      // cloth, so its error is the fast run's; only the time differs.
      SimRun fast_busy;
      withOneCoreBusy(true, [&] { fast_busy = runScene(config, fast_q, frames); });
      for (int f = 0; f < frames; ++f) {
        if (fast_busy.frames[f] != fast.frames[f]) throw gp::Error(scene + ": the run with a core busy differs");
      }
      const auto conv = runDistanceMm(truth, finer);
      const auto err = runDistanceMm(fast, truth);
      std::vector<std::tuple<const char*, const SimRun*, std::pair<double, double>>> rows = {
          {"physics_truth", &truth, conv}, {"physics_fast", &fast, err}, {"physics_fast_busy", &fast_busy, err}};
      std::vector<std::tuple<const char*, const SimRun*, Quality>> stat_rows = {
          {"physics_truth", &truth, truth_q}, {"physics_half_step", &finer, finer_q}, {"physics_fast", &fast, fast_q}};
      SimRun vbd, vbd_finer, vbd_busy, vbd_swept;
      if (o.vbd_substeps > 0) {
        // Held where pinched (flypaper), as VBD is meant to run as the truth.
        const Quality q{gp::SolverMethod::kVbd, o.vbd_substeps, o.vbd_iterations, true},
            finer_vbd{gp::SolverMethod::kVbd, 2 * o.vbd_substeps, o.vbd_iterations, true},
            swept_vbd{gp::SolverMethod::kVbd, o.vbd_substeps, 3 * o.vbd_iterations, true};
        vbd = runScene(config, q, frames);
        vbd_finer = runScene(config, finer_vbd, frames);
        withOneCoreBusy(true, [&] { vbd_busy = runScene(config, q, frames); });
        const auto vbd_conv = runDistanceMm(vbd, vbd_finer);
        rows.emplace_back("vbd", &vbd, vbd_conv);
        rows.emplace_back("vbd_busy", &vbd_busy, vbd_conv);
        rows.emplace_back("vbd_vs_truth", &vbd, runDistanceMm(vbd, truth));
        stat_rows.emplace_back("vbd", &vbd, q);
        stat_rows.emplace_back("vbd_half_step", &vbd_finer, finer_vbd);
        if (o.vbd_sweep_check) {
          // The same step with three times the sweeps: how much of the change on halving the step is the
          // iterations' error rather than the step's.
          vbd_swept = runScene(config, swept_vbd, frames);
          rows.emplace_back("vbd_3x_sweeps", &vbd_swept, runDistanceMm(vbd, vbd_swept));
          stat_rows.emplace_back("vbd_3x_sweeps", &vbd_swept, swept_vbd);
        }
      }
      SimRun bf, bt;
      if (scene == "flag") {
        // The peer: Bullet's soft-body cloth at the fast substep count, against Bullet at the truth count.
        const gp::BulletRun b_fast = gp::runBulletFlag(config, fast_substeps, frames);
        const gp::BulletRun b_truth = gp::runBulletFlag(config, truth_substeps, frames);
        bf.frames = b_fast.frames;
        bf.ms_per_frame = b_fast.ms_per_frame;
        bf.finite = b_fast.finite;
        // Bullet reports no strain: measure it on the grid's edges like our solver does.
        const gp::TriangleMesh grid = gp::makeGrid(config.grid_x, config.grid_y, config.width_m, config.height_m,
                                                   Eigen::Vector3d(0, 2.0 - config.height_m, 0),
                                                   Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
        for (const gp::MatrixX3dR& X : bf.frames) {
          for (int f = 0; f < grid.F.rows(); ++f) {
            for (int k = 0; k < 3; ++k) {
              const int a = grid.F(f, k), c = grid.F(f, (k + 1) % 3);
              const double rest_len = (grid.V.row(a) - grid.V.row(c)).norm();
              bf.max_strain = std::max(bf.max_strain, std::abs((X.row(a) - X.row(c)).norm() / rest_len - 1.0));
            }
          }
        }
        bt.frames = b_truth.frames;
        rows.emplace_back("bullet", &bf, runDistanceMm(bf, bt));
      }
      // Step-independent statistics of truth, the half-step run and fast (pointwise distance means little where
      // the motion is chaotic: the flag, the falling sheet).
      for (const auto& [name, run, q] : stat_rows) {
        char line[320];
        std::snprintf(line, sizeof line, "%s,%s,%d,%d,%d,%.6f,%.6f,%.6f,%d,%d,%d,%.3f,%.6f\n", name, scene.c_str(),
                      static_cast<int>(run->frames.front().rows()), q.substeps,
                      q.iterations > 0 ? q.iterations : config.solver.stretch_iterations, run->mean_strain,
                      run->p99_strain, run->kinetic_j, run->max_inside, run->max_pinched, run->max_deep,
                      1000.0 * run->max_residual_m, run->max_strain_unheld);
        stats_csv << line;
      }
      auto rel = [](double a, double b) { return b != 0.0 ? 100.0 * std::abs(a - b) / std::abs(b) : 0.0; };
      std::printf("\r  statistics on halving the step: mean strain %.1f %%, p99 strain %.1f %%, kinetic energy %.1f %% "
                  "(relative change)\n", rel(truth.mean_strain, finer.mean_strain), rel(truth.p99_strain, finer.p99_strain),
                  rel(truth.kinetic_j, finer.kinetic_j));
      for (const auto& row : rows) {
        const SimRun& run = *std::get<1>(row);
        char line[256];
        const int vertices = static_cast<int>(run.frames.front().rows());
        std::snprintf(line, sizeof line, "%s,%s,%d,%.3f,%.3f,%.3f\n", std::get<0>(row), scene.c_str(), vertices,
                      run.ms_per_frame, std::get<2>(row).first, std::get<2>(row).second);
        csv << line;
        std::printf("\r%-17s %-18s %9d %13.3f %14.3f %13.3f %9.1f%% %7d %8d%s\n", std::get<0>(row), scene.c_str(),
                    vertices, run.ms_per_frame, std::get<2>(row).first, std::get<2>(row).second, 100.0 * run.max_strain,
                    run.max_inside, run.max_pinched, run.finite ? "" : "  NOT FINITE");
      }
      progress.update(++done);
    }
  }
  progress.finish();
  writeBench(o.out, csv.str());
  const std::string stats_path = stem(o.out) + "_statistics.csv";
  gp::writeFileAtomically(stats_path, [&](std::ostream& out) { out << stats_csv.str(); });
  std::printf("wrote %s\n", stats_path.c_str());
  std::printf("truth: %d substeps (garments %d), its error column is the change when the step is halved; "
              "fast: %d substeps (garments %d) against truth (fast_busy: the same with one core busy); stretch sweeps as in each scene; "
              "vbd: %d substeps x %d iterations, held where pinched, its error the change on halving its step (vbd_vs_truth: against XPBD's truth; vbd_3x_sweeps: the change with 3x its iterations); "
              "%d frames at 30 Hz from rest (garments: the ramp from the rest pose into CMU 01_01)\n",
              o.truth_substeps, o.garment_truth_substeps, o.fast_substeps, o.garment_fast_substeps, o.vbd_substeps,
              o.vbd_iterations, frames);
}

}  // namespace

Command addBenchSim(CLI::App& bench) {
  auto o = std::make_shared<BenchSimOptions>();
  auto* cmd = bench.add_subcommand("sim", "Solver time against error: flag, cloth ball, every garment");
  cmd->add_option("--out", o->out, "output CSV")->required();
  cmd->add_option("--resolutions", o->resolutions, "grid sizes N (N x N vertices; garments about N^2)")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "frames per run")->capture_default_str();
  cmd->add_option("--scenes", o->scenes, "scene names in config/scenes/")->capture_default_str();
  cmd->add_option("--truth-substeps", o->truth_substeps, "grid scenes' ground-truth quality")->capture_default_str();
  cmd->add_option("--fast-substeps", o->fast_substeps, "grid scenes' fast quality")->capture_default_str();
  cmd->add_option("--garment-truth-substeps", o->garment_truth_substeps, "garments' ground-truth quality")
      ->capture_default_str();
  cmd->add_option("--garment-fast-substeps", o->garment_fast_substeps, "garments' fast quality")
      ->capture_default_str();
  cmd->add_option("--vbd-substeps", o->vbd_substeps, "Vertex Block Descent's substeps (0: no VBD rows)")
      ->capture_default_str();
  cmd->add_option("--vbd-iterations", o->vbd_iterations, "Vertex Block Descent's iterations per substep")
      ->capture_default_str();
  cmd->add_flag("!--no-vbd-sweep-check", o->vbd_sweep_check, "leave out VBD's run with three times the iterations");
  return {cmd, [o] { benchSim(*o); }};
}

}  // namespace gp::cli
