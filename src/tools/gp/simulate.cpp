// gp simulate: a scene simulated and written as a sequence, with its strain and contact figures.

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/physics/scene_run.h"
#include "garment_prediction/core/physics/cloth_quality.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct SimulateOptions {
  std::string scene, out, motion, joint_map, garment, summary_csv, truth_csv, method;
  int plan_shape = -1;  ///< garment scenes: the training plan's body shape (datasetBodyShape), -1: the scene's
  double chebyshev_rho = -1.0, contact_stiffness = 0.0;
  /// Count self-intersecting face pairs every this many frames (0: never; a CGAL pass costs about a step).
  int self_intersections_every = 10;
  int frames = 300, substeps = 0, stretch_iterations = 0, resolution = 0, threads = 0, anderson_window = -1;
  /// After this many frames, continue at refine_substeps x refine_iterations (0: the run's own) (-1: never).
  int refine_from = -1, refine_substeps = 0, refine_iterations = 0;
  bool fixed_threads = false, no_coarse = false, hold_pinched = false, self_collision = false;
  bool busy_core = false;  ///< another thread spinning on one core while it runs
  bool no_self_collision = false;
};

gp::SceneConfig sceneFromOptions(const SimulateOptions& o) {
  gp::SceneConfig c = gp::loadScene(o.scene, dataDir());
  if (o.substeps > 0) c.solver.substeps = o.substeps;
  if (o.stretch_iterations > 0) c.solver.stretch_iterations = o.stretch_iterations;
  if (o.resolution > 0) c.grid_x = c.grid_y = o.resolution;
  if (o.threads > 0) c.solver.threads = o.threads;
  if (o.fixed_threads) c.solver.adapt_threads = false;
  if (o.no_coarse) c.solver.vbd.coarse_correction = false;
  if (o.hold_pinched) c.solver.vbd.hold_pinched = c.solver.newton.hold_pinched = true;
  if (o.self_collision && o.no_self_collision) throw gp::InputError("--self-collision and --no-self-collision");
  if (o.self_collision) c.solver.vbd.self_collision = true;
  if (o.no_self_collision) c.solver.vbd.self_collision = false;
  if (o.plan_shape >= 0) c.betas = gp::datasetBodyShape(o.plan_shape);
  if (!o.motion.empty()) c.motion = o.motion;
  if (!o.garment.empty()) c.garment_path = o.garment;
  if (!o.joint_map.empty()) c.joint_map_path = o.joint_map;
  if (!o.method.empty()) c.solver.method = gp::parseSolverMethod(o.method);
  if (o.chebyshev_rho >= 0) c.solver.projective.chebyshev_rho = c.solver.vbd.chebyshev_rho = o.chebyshev_rho;
  if (o.contact_stiffness > 0) {
    c.solver.projective.contact_stiffness_n_m = c.solver.vbd.contact_stiffness_n_m =
        c.solver.newton.contact_stiffness_n_m = o.contact_stiffness;
  }
  if (o.anderson_window >= 0) c.solver.vbd.anderson_window = o.anderson_window;
  gp::validateSolverConfig(c.solver);
  return c;
}

/// The truth's figures of a garment run (cloth_quality.h): at the pre-roll's end, the worst of the motion's frames,
/// and the self-contact's.
struct TruthFigures {
  std::unique_ptr<gp::ClothQualityMeter> meter;
  gp::ClothQuality preroll_end, motion_worst;
  int motion_frames = 0, preroll_frames = 0;
  long over_1_5_total = 0, edges = 0;
  int max_self_pairs = 0, max_self_pressed = 0, self_crossed = 0;
  gp::StepTimes times;  ///< summed over the frames
  int timed_frames = 0;

  /// After frame `done` of a garment scene: the pre-roll's end or a motion frame, self-intersections counted every
  /// `every` frames (0: never) and at the pre-roll's end.
  void measure(int done, const gp::ClothScene& scene, int every) {
    if (!meter) meter = std::make_unique<gp::ClothQualityMeter>(scene.restMesh());
    edges = meter->numEdges();
    const int first = preroll_frames = scene.firstMotionFrame();
    const bool at_preroll_end = first > 0 && done == first;
    const bool count = every > 0 && (done % every == 0 || at_preroll_end);
    if (done <= first && !at_preroll_end) return;
    const gp::ClothQuality q = meter->measure(scene.solver().positions(), count);
    if (at_preroll_end) {
      preroll_end = q;
      return;
    }
    ++motion_frames;
    over_1_5_total += q.edges_over_1_5;
    motion_worst.max_strain = std::max(motion_worst.max_strain, q.max_strain);
    motion_worst.p99_strain = std::max(motion_worst.p99_strain, q.p99_strain);
    motion_worst.edges_over_1_5 = std::max(motion_worst.edges_over_1_5, q.edges_over_1_5);
    motion_worst.edges_over_2 = std::max(motion_worst.edges_over_2, q.edges_over_2);
    motion_worst.self_intersections = std::max(motion_worst.self_intersections, q.self_intersections);
  }
  void addStats(const gp::StepStats& stats) {
    max_self_pairs = std::max(max_self_pairs, stats.num_self_pairs);
    max_self_pressed = std::max(max_self_pressed, stats.num_self_pressed);
    self_crossed += stats.num_self_crossed;
    times.contact_ms += stats.times.contact_ms;
    times.self_ms += stats.times.self_ms;
    times.sweeps_ms += stats.times.sweeps_ms;
    times.coarse_ms += stats.times.coarse_ms;
    times.step_ms += stats.times.step_ms;
    ++timed_frames;
  }
  /// The mean of a part's time over the frames [ms].
  double perFrame(double sum_ms) const { return timed_frames > 0 ? sum_ms / timed_frames : 0.0; }
  void print(const SimulateOptions& o, const gp::SceneConfig& config, const gp::ClothSequence& seq) const {
    if (config.solver.method == gp::SolverMethod::kVbd && config.solver.vbd.self_collision) {
      std::printf("  self-contact: at most %d pairs in a substep, %d of them pressed; %d found crossed at a substep's "
                  "start over the run (pushed back to their side)\n", max_self_pairs, max_self_pressed, self_crossed);
    }
    std::printf("  time per frame: body contact %.1f ms, self-contact search %.1f, sweeps %.1f, coarse level %.1f, "
                "the rest %.1f (of %.1f)\n", perFrame(times.contact_ms), perFrame(times.self_ms),
                perFrame(times.sweeps_ms), perFrame(times.coarse_ms),
                perFrame(times.step_ms - times.contact_ms - times.self_ms - times.sweeps_ms - times.coarse_ms),
                perFrame(times.step_ms));
    if (!meter) return;
    auto pairs = [](long n) { return n < 0 ? std::string("not counted") : std::to_string(n); };
    if (o.frames < preroll_frames) {
      std::printf("  pre-roll (%d frames): its end not reached in %d frames\n", preroll_frames, o.frames);
    } else if (seq.first_motion_frame > 0) {
      std::printf("  pre-roll (%d frames, not scored): at its end %d edges over 2x their rest length, %d over 1.5x, "
                  "p99 strain %.1f %%, %s self-intersecting face pairs\n", seq.first_motion_frame,
                  preroll_end.edges_over_2, preroll_end.edges_over_1_5, 100.0 * preroll_end.p99_strain,
                  pairs(preroll_end.self_intersections).c_str());
    }
    std::printf("  motion (%d frames): worst frame %d edges over 2x, %d over 1.5x (%.3f %% of edges; %.4f %% on "
                "average), p99 strain %.1f %%, %s self-intersecting face pairs (every %d frames)\n", motion_frames,
                motion_worst.edges_over_2, motion_worst.edges_over_1_5, 100.0 * motion_worst.edges_over_1_5 / edges,
                motion_frames > 0 ? 100.0 * over_1_5_total / motion_frames / edges : 0.0,
                100.0 * motion_worst.p99_strain, pairs(motion_worst.self_intersections).c_str(),
                o.self_intersections_every);
  }
};

/// The truth's figures of a garment run (docs/bench/truth.csv, scripts/truth_figures): the pre-roll's end and the
/// worst motion frame.
void appendTruthRow(const SimulateOptions& o, const gp::SceneConfig& config, const gp::ClothSequence& seq,
                    double ms_per_frame, const TruthFigures& truth, int one_thread_frames) {
  const gp::SolverConfig& s = config.solver;
  const gp::ClothQuality& preroll = truth.preroll_end;
  const gp::ClothQuality& worst = truth.motion_worst;
  const double worst_over_1_5 = static_cast<double>(worst.edges_over_1_5) / truth.edges;
  const double mean_over_1_5 =
      truth.motion_frames > 0 ? static_cast<double>(truth.over_1_5_total) / truth.motion_frames / truth.edges : 0.0;
  std::ostringstream row;
  row << config.name << ',' << config.motion.substr(config.motion.find_last_of('/') + 1) << ','
      << (o.plan_shape >= 0 ? "plan shape " + std::to_string(o.plan_shape) : std::string("scene's")) << ','
      << seq.rest.V.rows() << ',' << seq.first_motion_frame << ',' << o.frames - seq.first_motion_frame << ','
      << gp::solverMethodName(s.method) << ',' << s.substeps << ',' << s.stretch_iterations << ','
      << (s.method == gp::SolverMethod::kVbd && s.vbd.self_collision ? 1 : 0) << ',' << config.arm_clearance_m << ','
      << ms_per_frame << ',' << preroll.edges_over_2 << ',' << preroll.edges_over_1_5 << ',' << preroll.p99_strain
      << ',' << preroll.self_intersections << ',' << worst.edges_over_2 << ',' << worst_over_1_5 << ','
      << mean_over_1_5 << ',' << worst.p99_strain << ',' << worst.self_intersections << ',' << truth.max_self_pairs << ','
      << o.self_intersections_every << ',' << truth.perFrame(truth.times.contact_ms) << ','
      << truth.perFrame(truth.times.self_ms) << ',' << truth.perFrame(truth.times.sweeps_ms) << ','
      << truth.perFrame(truth.times.coarse_ms) << ',' << s.threads << ',' << one_thread_frames << ','
      << (o.busy_core ? 1 : 0);
  gp::appendCsvRow(o.truth_csv,
                   "scene,motion,body,vertices,preroll_frames,motion_frames,method,substeps,iterations,"
                   "self_collision,arm_clearance_m,ms_per_frame,preroll_edges_over_2,preroll_edges_over_1_5,"
                   "preroll_p99_strain,preroll_self_intersections,worst_edges_over_2,worst_share_over_1_5,"
                   "mean_share_over_1_5,worst_p99_strain,worst_self_intersections,max_self_pairs,counted_every,"
                   "contact_ms,self_ms,sweeps_ms,coarse_ms,threads,one_thread_frames,busy_core",
                   row.str());
}

void simulate(const SimulateOptions& o) {
  if (o.frames < 1) throw gp::InputError("--frames must be at least 1");
  const gp::SceneConfig config = sceneFromOptions(o);
  gp::Progress progress("simulate " + config.name, o.frames);
  // Per-run figures: the worst of each step's statistics, mean and 99th-percentile strain averaged over frames,
  // and (garments) how far the garment's centre strayed from the pelvis, in the pelvis's frame (a garment that slid
  // off the body shows).
  double max_stretch = 0.0, mean_stretch = 0.0, p99_stretch = 0.0, max_penetration = 0.0, seconds = 0.0;
  double max_offset = 0.0, max_stretch_unheld = 0.0;
  int max_inside = 0, max_pinched = 0, max_held = 0, max_deep = 0, max_deep_unheld = 0, late_contacts = 0;
  double max_residual = 0.0;
  TruthFigures truth;
  std::optional<Eigen::Vector3d> rest_offset;
  double thickness_m = 0.0;
  double stats_seconds = 0.0;
  int one_thread_frames = 0;
  auto onFrame = [&](int done, gp::ClothScene& scene, double step_s) {
    if (done == o.refine_from) {
      const gp::SolverConfig& c = scene.solver().config();
      scene.solver().setQuality(o.refine_substeps > 0 ? o.refine_substeps : c.substeps,
                                o.refine_iterations > 0 ? o.refine_iterations : c.stretch_iterations);
    }
    seconds += step_s;
    one_thread_frames += scene.solver().threadsInUse() == 1 ? 1 : 0;
    thickness_m = scene.solver().material().thickness_m;
    // The statistics are computed when first read after a step, outside step()'s time: timed apart.
    const auto stats_t0 = std::chrono::steady_clock::now();
    const gp::StepStats& stats = scene.solver().lastStats();
    stats_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - stats_t0).count();
    max_stretch = std::max(max_stretch, stats.max_stretch);
    mean_stretch += stats.mean_stretch / o.frames;
    p99_stretch += stats.p99_stretch / o.frames;
    max_penetration = std::max(max_penetration, stats.max_penetration_m);
    max_inside = std::max(max_inside, stats.num_inside);
    max_pinched = std::max(max_pinched, stats.num_pinched);
    max_held = std::max(max_held, stats.num_held);
    max_deep = std::max(max_deep, stats.num_deep);
    max_deep_unheld = std::max(max_deep_unheld, stats.num_deep_unheld);
    max_stretch_unheld = std::max(max_stretch_unheld, stats.max_stretch_unheld);
    max_residual = std::max(max_residual, stats.residual_m);
    late_contacts += stats.num_late_contacts;
    truth.addStats(stats);
    if (scene.bodyPose()) {
      // In the pelvis's frame: the world offset also turned with the body (a shirt whose centre sits 5 cm in front
      // of the pelvis read 10 cm of drift when the body turned round).
      const gp::Skeleton skeleton = scene.body()->skeleton(*scene.bodyPose());
      const Eigen::Vector3d offset = skeleton.world_T_joint[0].linear().transpose() *
                                     (scene.solver().positions().colwise().mean().transpose() - skeleton.jointPosition(0));
      if (!rest_offset) rest_offset = offset;
      max_offset = std::max(max_offset, (offset - *rest_offset).norm());
    }
    truth.measure(done, scene, o.self_intersections_every);
    progress.update(done);
  };
  if (o.refine_from != -1 && (o.refine_from < 1 || o.refine_from >= o.frames)) {
    throw gp::InputError("--refine-from must be a frame count within [1, --frames)");
  }
  if (o.refine_substeps < 0 || o.refine_iterations < 0) {
    throw gp::InputError("--refine-substeps and --refine-iterations must not be negative");
  }
  gp::ClothSequence seq;
  withOneCoreBusy(o.busy_core, [&] { seq = gp::simulateScene(config, o.frames, onFrame); });
  progress.finish();
  if (o.refine_from > 0) {
    // The file's scene is the run's start; a reader repeating the run must know it changed.
    seq.scene_yaml += "\n# gp simulate --refine-from " + std::to_string(o.refine_from) + " --refine-substeps " +
                      std::to_string(o.refine_substeps) + " --refine-iterations " + std::to_string(o.refine_iterations) +
                      "\n";
  }
  gp::saveSequence(seq, o.out);
  const int n = static_cast<int>(seq.rest.V.rows());
  std::printf("%s: %d frames of %d vertices, %.2f ms/frame (%s, %d substeps x %d iterations)\n"
              "  edge strain max %.1f %%, mean %.2f %%, 99th percentile %.1f %%; penetration max %.1f mm (thickness %.1f mm), at most %d "
              "vertices inside, %d pinched between body parts, %d held by the solver in a substep; garment centre "
              "moved %.0f mm in the pelvis's frame\n",
              o.out.c_str(), o.frames, n, 1000.0 * seconds / o.frames, gp::solverMethodName(config.solver.method),
              config.solver.substeps,
              config.solver.stretch_iterations, 100.0 * max_stretch, 100.0 * mean_stretch, 100.0 * p99_stretch,
              1000.0 * max_penetration,
              1000.0 * thickness_m, max_inside, max_pinched, max_held, 1000.0 * max_offset);
  std::printf("  issue 11's contact targets: at most %d vertices more than 2 mm inside, %d of them neither held nor "
              "pinned (target 10), worst strain of an edge outside the held regions %.0f %% (target 20 %%)\n",
              max_deep, max_deep_unheld, 100.0 * max_stretch_unheld);
  if (config.solver.method != gp::SolverMethod::kXpbd) {
    std::printf("  %s: largest move in a substep's last iteration %.3f mm (residual), %d vertices pushed out "
                "after a solve they were not in contact for\n", gp::solverMethodName(config.solver.method), 1000.0 * max_residual,
                late_contacts);
  }
  truth.print(o, config, seq);
  std::printf("  threads: %d of %d frames on one thread, the others on %d\n", one_thread_frames, o.frames,
              config.solver.threads);
  std::printf("  statistics: %.2f ms/frame more, only when read (here every frame; cloth_sim_node once a second)\n",
              1000.0 * stats_seconds / o.frames);
  if (!o.truth_csv.empty()) {
    if (!truth.meter) throw gp::InputError("--truth-csv: garment scenes only");
    appendTruthRow(o, config, seq, 1000.0 * seconds / o.frames, truth, one_thread_frames);
  }
  if (!o.summary_csv.empty()) {
    std::ostringstream row;
    row << config.name << ',' << (config.kind == gp::SceneKind::kGarment ? config.motion : std::string("-")) << ','
        << n << ',' << o.frames << ',' << config.solver.substeps << ',' << config.solver.stretch_iterations << ','
        << 1000.0 * seconds / o.frames << ',' << max_stretch << ',' << mean_stretch << ',' << p99_stretch << ','
        << 1000.0 * max_penetration << ',' << max_inside << ',' << max_pinched << ',' << 1000.0 * max_offset << ','
        << max_deep << ',' << max_stretch_unheld << ',' << gp::solverMethodName(config.solver.method) << ','
        << 1000.0 * max_residual << ',' << late_contacts << ',' << (gp::holdsPinched(config.solver) ? 1 : 0) << ','
        << max_held << ',' << max_deep_unheld;
    gp::appendCsvRow(o.summary_csv,
                     "scene,motion,vertices,frames,substeps,stretch_iterations,ms_per_frame,max_strain,mean_strain,"
                     "p99_strain,max_penetration_mm,max_inside,max_pinched,max_centre_offset_mm,max_deeper_2mm,"
                     "max_strain_unheld,method,max_residual_mm,late_contacts,hold_pinched,max_held,"
                     "max_deeper_2mm_unheld",
                     row.str());
  }
}

}  // namespace

Command addSimulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  auto* cmd = app.add_subcommand("simulate", "Simulate a scene and write the sequence (HDF5)");
  cmd->add_option("--scene", o->scene, "scene file (config/scenes/*.yaml)")->required();
  cmd->add_option("--frames", o->frames, "frames to simulate")->capture_default_str();
  cmd->add_option("--out", o->out, "output .h5")->required();
  cmd->add_option("--substeps", o->substeps, "override the scene's substeps");
  cmd->add_option("--stretch-iterations", o->stretch_iterations, "override the scene's stretch sweeps");
  cmd->add_option("--summary-csv", o->summary_csv, "append the run's figures (strain, penetration) as a CSV row");
  cmd->add_option("--self-intersections-every", o->self_intersections_every,
                  "count self-intersecting face pairs (CGAL) every N frames and at the pre-roll's end (0: never)")
      ->capture_default_str();
  cmd->add_option("--resolution", o->resolution, "grid scenes: N x N vertices");
  cmd->add_option("--method", o->method, "override the scene's solver: xpbd, projective, vbd or newton");
  cmd->add_option("--chebyshev-rho", o->chebyshev_rho, "projective, vbd: Chebyshev spectral radius estimate (0 = off)");
  cmd->add_option("--contact-stiffness", o->contact_stiffness, "projective, vbd, newton: contact penalty [N/m]");
  cmd->add_option("--anderson-window", o->anderson_window, "vbd: Anderson acceleration's history (0 = off)");
  cmd->add_option("--threads", o->threads, "solver threads at most (the result does not depend on it)");
  cmd->add_flag("--hold-pinched", o->hold_pinched, "vbd, newton: cloth pinched between body parts moves with them");
  cmd->add_flag("--self-collision", o->self_collision, "vbd: the cloth's contact with itself");
  cmd->add_flag("--no-self-collision", o->no_self_collision, "vbd: without it (the shipped garment scenes have it)");
  cmd->add_option("--plan-shape", o->plan_shape, "garment scenes: the body of the training plan's shape K");
  cmd->add_option("--truth-csv", o->truth_csv,
                  "garment scenes: append the truth's figures (pre-roll's end, worst motion frame) as a CSV row");
  cmd->add_flag("--no-coarse", o->no_coarse, "vbd: without the coarse-level correction");
  cmd->add_flag("--fixed-threads", o->fixed_threads, "always run on --threads (no fallback to one thread under load)");
  cmd->add_flag("--busy-core", o->busy_core, "time it with another thread spinning on one core (a loaded machine)");
  cmd->add_option("--refine-from", o->refine_from,
                  "after this many frames, continue at --refine-substeps x --refine-iterations (against the same run "
                  "without it: the step's and the sweeps' error from a common state)");
  cmd->add_option("--refine-substeps", o->refine_substeps, "--refine-from: substeps (0: the run's)");
  cmd->add_option("--refine-iterations", o->refine_iterations, "--refine-from: iterations per substep (0: the run's)");
  cmd->add_option("--motion", o->motion, "garment scenes: override the motion (BVH or procedural:<kind>)");
  cmd->add_option("--joint-map", o->joint_map, "garment scenes: the BVH's joint map (config/joint_maps/*.yaml)");
  cmd->add_option("--garment", o->garment, "garment scenes: override the garment (an OBJ fitted to the body's rest pose)");
  return {cmd, [o] { simulate(*o); }};
}

}  // namespace gp::cli
