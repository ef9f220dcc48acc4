// gp: the package's command-line tool. One subcommand per job; every one has --help, fails with a one-line
// error and a non-zero exit on bad input, and writes files atomically.

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <tuple>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <CLI/CLI.hpp>

#include "garment_prediction/core/atomic_file.h"
#include "garment_prediction/core/body_model.h"
#include "garment_prediction/core/bullet_cloth.h"
#include "garment_prediction/core/cloth_scene.h"
#include "garment_prediction/core/cloth_sequence.h"
#include "garment_prediction/core/error.h"
#include "garment_prediction/core/garment_generator.h"
#include "garment_prediction/core/garment_skinner.h"
#include "garment_prediction/core/mannequin.h"
#include "garment_prediction/core/mesh_io.h"
#include "garment_prediction/core/mesh_processing.h"
#include "garment_prediction/core/motion_source.h"
#include "garment_prediction/core/multiprecision_sequence.h"
#include "garment_prediction/core/progress.h"
#include "garment_prediction/core/learn/garment_dataset.h"
#include "gp/commands.h"

#ifndef GP_DATA_DIR
#define GP_DATA_DIR "."
#endif

namespace {

const std::string kDataDir = GP_DATA_DIR;
const std::string kDefaultBody = kDataDir + "/models/mannequin.h5";
const std::string kDefaultJointMap = kDataDir + "/config/cmu_joint_map.yaml";
const std::string kDefaultBvh = "/usr/share/assimp/models/BVH/01_01.bvh";

}  // namespace

std::string gp::cli::stem(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  return dot == std::string::npos || (slash != std::string::npos && dot < slash) ? path : path.substr(0, dot);
}

std::string gp::cli::lossCsvStart(const std::string& path, const std::string& header, bool resume) {
  std::ostringstream csv;
  csv << header << '\n';
  // A resumed run keeps the rows of the epochs it does not repeat.
  if (resume && std::filesystem::exists(path)) {
    std::ifstream old(path);
    std::string line;
    std::getline(old, line);
    while (std::getline(old, line)) csv << line << '\n';
  }
  return csv.str();
}

std::string gp::cli::plotLossCurve(const std::string& csv_path) {
  const std::string png = stem(csv_path) + ".png";
  const std::string cmd = "/usr/bin/python3 '" + dataDir() + "/scripts/plot_loss.py' '" + csv_path + "' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) throw gp::FileError(png + ": plotting failed (needs python3-matplotlib)");
  return png;
}

void gp::cli::writeBench(const std::string& out_csv, const std::string& csv) {
  gp::writeFileAtomically(out_csv, [&](std::ostream& out) { out << csv; });
  std::printf("wrote %s\n", out_csv.c_str());
  const size_t dot = out_csv.find_last_of('.');
  const std::string png = (dot == std::string::npos ? out_csv : out_csv.substr(0, dot)) + ".png";
  const std::string cmd = "/usr/bin/python3 '" + kDataDir + "/scripts/plot_bench.py' '" + out_csv + "' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) throw gp::FileError(png + ": plotting failed (needs python3-matplotlib)");
  std::printf("wrote %s\n", png.c_str());
}

namespace {
using gp::cli::writeBench;

std::unique_ptr<gp::SmplBody> openBody(const std::string& path) {
  return std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(path)));
}

void makeBody(const std::string& out, int vertices) {
  gp::MannequinConfig config;
  config.target_vertices = vertices;
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "building the mannequin (%d vertices)...\n", vertices);
  const gp::BodyModel model = gp::buildMannequin(config);
  gp::saveBodyModel(model, out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d vertices, %d faces, %zu primitives, built in %.1f s\n", out.c_str(), model.numVertices(),
              static_cast<int>(model.faces.rows()), model.primitives.size(), s);
}

void makeGarment(const std::string& style, const std::string& body_path, int vertices, const std::string& out) {
  gp::GarmentConfig config;
  config.style = gp::parseGarmentStyle(style);
  config.target_vertices = vertices > 0 ? vertices : gp::defaultGarmentVertices(config.style);
  const gp::BodyModel body = gp::loadBodyModel(body_path);
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "building %s (target %d vertices)...\n", style.c_str(), config.target_vertices);
  const gp::TriangleMesh mesh = gp::makeGarment(body, config);
  if (!gp::isManifoldOriented(mesh)) throw gp::InputError("generated garment is not manifold and oriented");
  gp::saveObj(mesh, out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d vertices, %d faces, %d boundary edges, mean edge %.1f mm, built in %.1f s\n", out.c_str(),
              static_cast<int>(mesh.V.rows()), static_cast<int>(mesh.F.rows()), gp::countBoundaryEdges(mesh),
              1000.0 * gp::meanEdgeLength(mesh), s);
}

void bodyInfo(const std::string& path) {
  const gp::BodyModel m = gp::loadBodyModel(path);
  const gp::SmplBody body(std::make_shared<const gp::BodyModel>(m));
  const auto& J = body.restJoints();
  std::printf("%s: %d vertices, %d faces, pose blend shapes: %s, primitives: %zu\n", path.c_str(), m.numVertices(),
              static_cast<int>(m.faces.rows()), m.hasPoseBlendShapes() ? "yes" : "no", m.primitives.size());
  std::printf("height %.3f m, pelvis at (%.3f, %.3f, %.3f) m\n",
              m.v_template.col(1).maxCoeff() - m.v_template.col(1).minCoeff(), J(0, 0), J(0, 1), J(0, 2));
}

void retarget(const std::string& bvh, const std::string& map, const std::string& body_path) {
  const auto body = openBody(body_path);
  gp::MotionSourceConfig config;
  config.joint_map_path = map;
  gp::RetargetReport r;
  const gp::Motion m = gp::openMotion(bvh, *body, config, &r);
  int bad = 0;
  for (const gp::SmplPose& p : m.frames) bad += gp::checkPose(p).empty() ? 0 : 1;
  std::printf("%s: %zu frames at %.3f Hz (%.1f s), %d invalid poses\n", bvh.c_str(), m.frames.size(), m.fps,
              m.durationS(), bad);
  std::printf("dropped %d leading frame(s): the first frame jumps into the second at %.0f rad/s\n",
              r.dropped_start_frames, r.start_jump_rad_s);
  std::printf("scale %.5f m/unit, BVH rest pose is %.1f deg from the T-pose at most\n", r.scale_m_per_unit,
              r.max_rest_alignment_deg);
  std::printf("bone direction error: mean %.2e deg, max %.2e deg\n", r.mean_bone_direction_error_deg,
              r.max_bone_direction_error_deg);
  std::printf("joint position error (bone lengths differ): mean %.1f mm, max %.1f mm\n",
              1000.0 * r.mean_joint_position_error_m, 1000.0 * r.max_joint_position_error_m);
  if (bad > 0) throw gp::InputError("retargeting produced invalid poses");
}

/// Reference skinning: all 24 weights, double precision, no caching; checks the fast path.
void referenceSkin(const gp::SmplBody& body, const gp::GarmentSkinner& skinner, const gp::Skeleton& s,
                   gp::MatrixX3dR& out) {
  const auto& B = body.restVertices();
  const auto& F = body.model().faces;
  const auto& bind = skinner.binding();
  out.resize(skinner.numVertices(), 3);
  for (int i = 0; i < skinner.numVertices(); ++i) {
    const int f = bind.body_face[i];
    Eigen::VectorXd w = Eigen::VectorXd::Zero(gp::kNumJoints);
    Eigen::Vector3d rest = bind.offset_m.row(i).transpose();
    for (int k = 0; k < 3; ++k) {
      w += bind.barycentric(i, k) * body.model().weights.row(F(f, k)).transpose();
      rest += bind.barycentric(i, k) * B.row(F(f, k)).transpose();
    }
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int j = 0; j < gp::kNumJoints; ++j) p += w[j] * (s.skinning[j] * rest);
    out.row(i) = p.transpose();
  }
}

void benchSkin(const std::string& body_path, const std::string& bvh, const std::string& map, int frames,
               const std::string& out_csv) {
  const auto body = openBody(body_path);
  gp::MotionSourceConfig config;
  config.joint_map_path = map;
  const gp::Motion motion = gp::openMotion(bvh, *body, config);
  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm\n";
  std::printf("%-10s %-14s %9s %13s %14s %13s\n", "method", "scene", "vertices", "ms_per_frame", "mean_error_mm",
              "max_error_mm");
  for (const std::string name : {"long_sleeves", "short_sleeves", "trousers"}) {
    gp::GarmentSkinner skinner(*body, gp::loadMesh(kDataDir + "/models/" + name + ".obj"));
    gp::MatrixX3fR V;
    gp::MatrixX3dR ref;
    gp::Progress progress("bench skin " + name, frames);
    double total_s = 0.0, err_sum = 0.0, err_max = 0.0;
    long err_n = 0;
    for (int f = 0; f < frames; ++f) {
      const gp::SmplPose& pose = motion.frames[f % motion.frames.size()];
      const auto t0 = std::chrono::steady_clock::now();
      const gp::Skeleton s = body->skeleton(pose);
      skinner.skin(pose, s, V);
      total_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (f % 10 == 0) {
        referenceSkin(*body, skinner, s, ref);
        for (int i = 0; i < V.rows(); ++i) {
          const double e = (V.row(i).cast<double>() - ref.row(i)).norm();
          err_sum += e;
          err_max = std::max(err_max, e);
          ++err_n;
        }
      }
      progress.update(f + 1);
    }
    progress.finish();
    const double ms = 1000.0 * total_s / frames;
    char line[256];
    std::snprintf(line, sizeof line, "lbs,%s,%d,%.4f,%.5f,%.5f\n", name.c_str(), skinner.numVertices(), ms,
                  1000.0 * err_sum / err_n, 1000.0 * err_max);
    csv << line;
    std::printf("%-10s %-14s %9d %13.4f %14.5f %13.5f\n", "lbs", name.c_str(), skinner.numVertices(), ms,
                1000.0 * err_sum / err_n, 1000.0 * err_max);
  }
  writeBench(out_csv, csv.str());
}

struct SimRun {
  std::vector<gp::MatrixX3dR> frames;
  double ms_per_frame = 0.0;
  bool finite = true;
  double max_strain = 0.0;
};

SimRun runScene(gp::SceneConfig config, int substeps, int frames) {
  config.solver.substeps = substeps;
  gp::ClothScene scene(config);
  SimRun run;
  double seconds = 0.0;
  for (int f = 0; f < frames; ++f) {
    const auto t0 = std::chrono::steady_clock::now();
    scene.step();
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.frames.push_back(scene.solver().positions());
    run.finite = run.finite && scene.solver().positions().allFinite();
    run.max_strain = std::max(run.max_strain, scene.solver().lastStats().max_stretch);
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
  std::string out;
};

void benchSim(const BenchSimOptions& o) {
  const std::vector<int>& resolutions = o.resolutions;
  const int frames = o.frames;
  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm\n";
  std::printf("%-14s %-12s %9s %13s %14s %13s %10s\n", "method", "scene", "vertices", "ms_per_frame", "mean_error_mm",
              "max_error_mm", "max_strain");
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
      gp::SceneConfig config = gp::loadScene(kDataDir + "/config/scenes/" + scene + ".yaml", kDataDir);
      config.grid_x = config.grid_y = r;
      int truth_substeps = o.truth_substeps, fast_substeps = o.fast_substeps;
      if (config.kind == gp::SceneKind::kGarment) {
        // The scene's garment remade at about r^2 vertices (same style, body and motion).
        gp::GarmentConfig garment;
        garment.style = gp::parseGarmentStyle(scene);
        garment.target_vertices = r * r;
        gp::saveObj(gp::makeGarment(gp::loadBodyModel(config.body_model_path), garment), garment_obj);
        config.garment_path = garment_obj;
        truth_substeps = o.garment_truth_substeps;
        fast_substeps = o.garment_fast_substeps;
      }
      // Truth quality, and its convergence: the same run with half the step.
      const SimRun truth = runScene(config, truth_substeps, frames);
      const SimRun finer = runScene(config, 2 * truth_substeps, frames);
      const SimRun fast = runScene(config, fast_substeps, frames);
      const auto conv = runDistanceMm(truth, finer);
      const auto err = runDistanceMm(fast, truth);
      std::vector<std::tuple<const char*, const SimRun*, std::pair<double, double>>> rows = {
          {"physics_truth", &truth, conv}, {"physics_fast", &fast, err}};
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
      for (const auto& row : rows) {
        const SimRun& run = *std::get<1>(row);
        char line[256];
        const int vertices = static_cast<int>(run.frames.front().rows());
        std::snprintf(line, sizeof line, "%s,%s,%d,%.3f,%.3f,%.3f\n", std::get<0>(row), scene.c_str(), vertices,
                      run.ms_per_frame, std::get<2>(row).first, std::get<2>(row).second);
        csv << line;
        std::printf("\r%-14s %-12s %9d %13.3f %14.3f %13.3f %9.1f%%%s\n", std::get<0>(row), scene.c_str(), vertices,
                    run.ms_per_frame, std::get<2>(row).first, std::get<2>(row).second, 100.0 * run.max_strain,
                    run.finite ? "" : "  NOT FINITE");
      }
      progress.update(++done);
    }
  }
  progress.finish();
  writeBench(o.out, csv.str());
  std::printf("truth: %d substeps (garments %d), its error column is the change when the step is halved; "
              "fast: %d substeps (garments %d) against truth; stretch sweeps as in each scene; %d frames at 30 Hz "
              "from rest (garments: the ramp from the rest pose into CMU 01_01)\n",
              o.truth_substeps, o.garment_truth_substeps, o.fast_substeps, o.garment_fast_substeps, frames);
}

struct SimulateOptions {
  std::string scene, out, motion, summary_csv;
  int frames = 300, substeps = 0, stretch_iterations = 0, resolution = 0;
};

gp::SceneConfig sceneFromOptions(const SimulateOptions& o) {
  gp::SceneConfig c = gp::loadScene(o.scene, kDataDir);
  if (o.substeps > 0) c.solver.substeps = o.substeps;
  if (o.stretch_iterations > 0) c.solver.stretch_iterations = o.stretch_iterations;
  if (o.resolution > 0) c.grid_x = c.grid_y = o.resolution;
  if (!o.motion.empty()) c.motion = o.motion;
  return c;
}

void simulate(const SimulateOptions& o) {
  if (o.frames < 1) throw gp::InputError("--frames must be at least 1");
  const gp::SceneConfig config = sceneFromOptions(o);
  gp::Progress progress("simulate " + config.name, o.frames);
  // Per-run figures: the worst of each step's statistics, mean and 99th-percentile strain averaged over frames,
  // and (garments) how far the garment's centre strayed from the pelvis (a garment that slid off the body shows).
  double max_stretch = 0.0, mean_stretch = 0.0, p99_stretch = 0.0, max_penetration = 0.0, seconds = 0.0;
  double max_offset = 0.0;
  int max_inside = 0, max_pinched = 0;
  std::optional<Eigen::Vector3d> rest_offset;
  double thickness_m = 0.0;
  double stats_seconds = 0.0;
  auto onFrame = [&](int done, const gp::ClothScene& scene, double step_s) {
    seconds += step_s;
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
    if (scene.bodyPose()) {
      const Eigen::Vector3d offset = scene.solver().positions().colwise().mean().transpose() -
                                     scene.body()->skeleton(*scene.bodyPose()).jointPosition(0);
      if (!rest_offset) rest_offset = offset;
      max_offset = std::max(max_offset, (offset - *rest_offset).norm());
    }
    progress.update(done);
  };
  const gp::ClothSequence seq = gp::simulateScene(config, o.frames, onFrame);
  progress.finish();
  gp::saveSequence(seq, o.out);
  const int n = static_cast<int>(seq.rest.V.rows());
  std::printf("%s: %d frames of %d vertices, %.2f ms/frame (%d substeps x %d stretch sweeps)\n"
              "  edge strain max %.1f %%, mean %.2f %%, 99th percentile %.1f %%; penetration max %.1f mm (thickness %.1f mm), at most %d "
              "vertices inside, %d pinched between body parts; garment centre moved %.0f mm from the pelvis\n",
              o.out.c_str(), o.frames, n, 1000.0 * seconds / o.frames, config.solver.substeps,
              config.solver.stretch_iterations, 100.0 * max_stretch, 100.0 * mean_stretch, 100.0 * p99_stretch,
              1000.0 * max_penetration,
              1000.0 * thickness_m, max_inside, max_pinched, 1000.0 * max_offset);
  std::printf("  statistics: %.2f ms/frame more, only when read (here every frame; cloth_sim_node once a second)\n",
              1000.0 * stats_seconds / o.frames);
  if (!o.summary_csv.empty()) {
    std::ostringstream row;
    row << config.name << ',' << (config.kind == gp::SceneKind::kGarment ? config.motion : std::string("-")) << ','
        << n << ',' << o.frames << ',' << config.solver.substeps << ',' << config.solver.stretch_iterations << ','
        << 1000.0 * seconds / o.frames << ',' << max_stretch << ',' << mean_stretch << ',' << p99_stretch << ','
        << 1000.0 * max_penetration << ',' << max_inside << ',' << max_pinched << ',' << 1000.0 * max_offset;
    gp::appendCsvRow(o.summary_csv,
                     "scene,motion,vertices,frames,substeps,stretch_iterations,ms_per_frame,max_strain,mean_strain,"
                     "p99_strain,max_penetration_mm,max_inside,max_pinched,max_centre_offset_mm",
                     row.str());
  }
}

struct MultiPrecisionOptions {
  std::string in, out, ply, table_csv;
  gp::MultiPrecisionConfig config;
  double t_low = NAN, t_high = NAN;
};

/// Region colours of the PLY: low blue, medium grey, high red.
Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> regionColors(const std::vector<gp::Region>& labels) {
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(labels.size(), 3);
  for (size_t i = 0; i < labels.size(); ++i) {
    switch (labels[i]) {
      case gp::Region::kLow: c.row(i) << 60, 110, 220; break;
      case gp::Region::kMedium: c.row(i) << 200, 200, 200; break;
      case gp::Region::kHigh: c.row(i) << 225, 60, 45; break;
    }
  }
  return c;
}

void multiprecision(MultiPrecisionOptions o) {
  if (std::isnan(o.t_low) != std::isnan(o.t_high)) throw gp::InputError("--t-low and --t-high go together");
  if (!std::isnan(o.t_low)) o.config.thresholds = gp::RegionThresholds{o.t_low, o.t_high};
  const gp::ClothSequence seq = gp::loadSequence(o.in);
  gp::MultiPrecisionReport r;
  gp::MultiPrecisionSequence mp = gp::makeMultiPrecision(seq, o.config, &r);
  mp.source_sequence = o.in;
  gp::saveMultiPrecision(mp, o.out);
  if (!o.ply.empty()) gp::savePly(mp.sequence.rest, regionColors(mp.labels), o.ply);
  const int n = static_cast<int>(seq.rest.V.rows()), n_mp = static_cast<int>(mp.sequence.rest.V.rows());
  const int P = o.config.sampling.samples;
  std::printf("%s: %s, %d vertices, %d faces, %zu frames; P = %d sampled frames\n", o.out.c_str(), seq.scene.c_str(), n,
              static_cast<int>(seq.rest.F.rows()), seq.frames.size(), P);
  std::printf("  thresholds t_low %.5f, t_high %.5f%s: low %d (%.1f %%), medium %d (%.1f %%), high %d (%.1f %%) vertices\n",
              mp.thresholds.t_low, mp.thresholds.t_high, o.config.thresholds ? " (given)" : " (from the fractions)", r.low,
              100.0 * r.low / n, r.medium, 100.0 * r.medium / n, r.high, 100.0 * r.high / n);
  std::printf("  multi-precision: %d vertices, %d faces (%d faces refined 1-to-4, %d transition faces, %d vertices "
              "removed by QEM)\n", n_mp, static_cast<int>(mp.sequence.rest.F.rows()), r.refined_faces, r.transition_faces,
              r.removed_vertices);
  std::printf("  sharpest face corner: %.1f deg (original %.1f deg)\n", r.min_angle_deg, r.original_min_angle_deg);
  std::printf("  time: degree %.0f ms, refine %.0f ms, coarsen %.0f ms, correspondence %.0f ms, total %.0f ms\n",
              r.degree_ms, r.division.refine_ms, r.division.coarsen_ms, r.division.correspondence_ms, r.total_ms);
  std::printf("  representation error (every frame to the multi-precision mesh and back): mean %.3f mm, max %.2f mm\n",
              1000.0 * r.mean_error_m, 1000.0 * r.max_error_m);
  if (!o.table_csv.empty()) {
    std::ostringstream row;
    row << seq.scene << ',' << seq.rest.F.rows() << ',' << n << ',' << seq.frames.size() << ',' << P << ','
        << mp.thresholds.t_low << ',' << mp.thresholds.t_high << ',' << r.low << ',' << r.medium << ',' << r.high << ','
        << mp.sequence.rest.F.rows() << ',' << n_mp << ',' << r.degree_ms << ',' << r.division.refine_ms << ','
        << r.division.coarsen_ms << ',' << r.division.correspondence_ms << ',' << r.total_ms << ','
        << 1000.0 * r.mean_error_m << ',' << 1000.0 * r.max_error_m << ',' << r.original_min_angle_deg << ','
        << r.min_angle_deg;
    gp::appendCsvRow(o.table_csv,
                     "scene,faces,vertices,frames,samples,t_low,t_high,low,medium,high,mp_faces,mp_vertices,degree_ms,"
                     "refine_ms,coarsen_ms,correspondence_ms,total_ms,mean_error_mm,max_error_mm,original_min_angle_deg,"
                     "min_angle_deg",
                     row.str());
  }
}

}  // namespace

const std::string& gp::cli::dataDir() { return kDataDir; }

int main(int argc, char** argv) {
  CLI::App app{"gp: garment_prediction's command-line tool"};
  app.require_subcommand(1);

  std::string out, body_path = kDefaultBody, style, bvh = kDefaultBvh, map = kDefaultJointMap;
  int vertices = 0, frames = 2000;

  auto* make_body = app.add_subcommand("make-body", "Build the procedural mannequin body model (HDF5)");
  make_body->add_option("--out", out, "output .h5")->required();
  make_body->add_option("--vertices", vertices, "target vertex count (default 4000)");

  auto* make_garment = app.add_subcommand("make-garment", "Build a procedural garment fitted to the mannequin (OBJ)");
  make_garment->add_option("--style", style, "long_sleeves | short_sleeves | trousers")->required();
  make_garment->add_option("--body", body_path, "body model .h5")->capture_default_str();
  make_garment->add_option("--vertices", vertices, "target vertex count (default: the paper's for the style)");
  make_garment->add_option("--out", out, "output .obj")->required();

  auto* body_info = app.add_subcommand("body-info", "Load a body model, check it, and print a summary");
  body_info->add_option("--model", body_path, "body model .h5")->required();

  auto* retarget_cmd = app.add_subcommand("retarget", "Retarget a BVH onto SMPL and report the tracking error");
  retarget_cmd->add_option("--bvh", bvh, "BVH file")->capture_default_str();
  retarget_cmd->add_option("--map", map, "YAML joint map")->capture_default_str();
  retarget_cmd->add_option("--body", body_path, "body model .h5")->capture_default_str();

  auto* bench = app.add_subcommand("bench", "Benchmarks (time against error), CSV output");
  bench->require_subcommand(1);
  auto* bench_skin = bench->add_subcommand("skin", "Garment skinning time per frame for every shipped garment");
  bench_skin->add_option("--out", out, "output CSV")->required();
  bench_skin->add_option("--frames", frames, "frames to time")->capture_default_str();
  bench_skin->add_option("--bvh", bvh, "motion")->capture_default_str();
  bench_skin->add_option("--body", body_path, "body model .h5")->capture_default_str();

  SimulateOptions sim;
  auto* simulate_cmd = app.add_subcommand("simulate", "Simulate a scene and write the sequence (HDF5)");
  simulate_cmd->add_option("--scene", sim.scene, "scene file (config/scenes/*.yaml)")->required();
  simulate_cmd->add_option("--frames", sim.frames, "frames to simulate")->capture_default_str();
  simulate_cmd->add_option("--out", sim.out, "output .h5")->required();
  simulate_cmd->add_option("--substeps", sim.substeps, "override the scene's substeps");
  simulate_cmd->add_option("--stretch-iterations", sim.stretch_iterations, "override the scene's stretch sweeps");
  simulate_cmd->add_option("--summary-csv", sim.summary_csv, "append the run's figures (strain, penetration) as a CSV row");
  simulate_cmd->add_option("--resolution", sim.resolution, "grid scenes: N x N vertices");
  simulate_cmd->add_option("--motion", sim.motion, "garment scenes: override the motion (BVH or procedural:<kind>)");

  BenchSimOptions bs;
  auto* bench_sim = bench->add_subcommand("sim", "Solver time against error: flag, cloth ball, every garment");
  bench_sim->add_option("--out", bs.out, "output CSV")->required();
  bench_sim->add_option("--resolutions", bs.resolutions, "grid sizes N (N x N vertices; garments about N^2)")
      ->capture_default_str();
  bench_sim->add_option("--frames", bs.frames, "frames per run")->capture_default_str();
  bench_sim->add_option("--scenes", bs.scenes, "scene names in config/scenes/")->capture_default_str();
  bench_sim->add_option("--truth-substeps", bs.truth_substeps, "grid scenes' ground-truth quality")->capture_default_str();
  bench_sim->add_option("--fast-substeps", bs.fast_substeps, "grid scenes' fast quality")->capture_default_str();
  bench_sim->add_option("--garment-truth-substeps", bs.garment_truth_substeps, "garments' ground-truth quality")
      ->capture_default_str();
  bench_sim->add_option("--garment-fast-substeps", bs.garment_fast_substeps, "garments' fast quality")
      ->capture_default_str();

  MultiPrecisionOptions mpo;
  auto* mp_cmd = app.add_subcommand("multiprecision",
                                    "Divide a sequence's mesh into low / medium / high deformation regions, coarsen and "
                                    "refine them, and carry the sequence onto the result (HDF5)");
  mp_cmd->add_option("--in", mpo.in, "sequence .h5 (gp simulate)")->required();
  mp_cmd->add_option("--out", mpo.out, "output .h5")->required();
  mp_cmd->add_option("--samples", mpo.config.sampling.samples, "P, sampled frames")->capture_default_str();
  mp_cmd->add_option("--interval", mpo.config.sampling.interval_frames, "frames between samples (0: spread over the sequence)")
      ->capture_default_str();
  mp_cmd->add_option("--first-frame", mpo.config.sampling.first_frame, "first sampled frame")->capture_default_str();
  mp_cmd->add_option("--smoothing", mpo.config.sampling.smoothing_iterations, "1-ring smoothing passes of the degree")
      ->capture_default_str();
  mp_cmd->add_option("--t-low", mpo.t_low, "explicit low threshold (with --t-high; else from the fractions)");
  mp_cmd->add_option("--t-high", mpo.t_high, "explicit high threshold");
  mp_cmd->add_option("--low-fraction", mpo.config.low_fraction, "share of vertices labelled low")->capture_default_str();
  mp_cmd->add_option("--high-fraction", mpo.config.high_fraction, "share of vertices labelled high")->capture_default_str();
  mp_cmd->add_option("--coarsening-rate", mpo.config.division.coarsening_rate, "share of the low region's vertices kept")
      ->capture_default_str();
  mp_cmd->add_option("--min-high-corners", mpo.config.division.min_high_corners, "high corners that make a face refined")
      ->capture_default_str();
  mp_cmd->add_option("--max-edge-ratio", mpo.config.division.max_edge_ratio,
                     "longest coarsened edge over the mean edge (0: unbounded)")->capture_default_str();
  mp_cmd->add_option("--min-angle", mpo.config.division.min_angle_deg, "sharpest corner of a coarsened face [deg]")
      ->capture_default_str();
  mp_cmd->add_flag("--smooth-original-vertices", mpo.config.division.smooth_original_vertices,
                   "apply Loop's vertex mask inside the refined region");
  mp_cmd->add_option("--ply", mpo.ply, "also write the multi-precision rest mesh coloured by region (PLY)");
  mp_cmd->add_option("--table-csv", mpo.table_csv, "append the figures as a CSV row (docs table)");

  const std::vector<gp::cli::Command> commands = {gp::cli::addDataset(app), gp::cli::addTrainGcn(app),
                                                     gp::cli::addTrainMlp(app), gp::cli::addTrainSr(app),
                                                     gp::cli::addEvalGcn(app), gp::cli::addBenchStream(*bench)};

  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& [cmd, run] : commands) {
      if (*cmd) run();
    }
    if (*make_body) makeBody(out, vertices > 0 ? vertices : 4000);
    if (*make_garment) makeGarment(style, body_path, vertices, out);
    if (*body_info) bodyInfo(body_path);
    if (*retarget_cmd) retarget(bvh, map, body_path);
    if (*bench_skin) benchSkin(body_path, bvh, map, frames, out);
    if (*simulate_cmd) simulate(sim);
    if (*bench_sim) benchSim(bs);
    if (*mp_cmd) multiprecision(mpo);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gp: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
