// gp bench skin: garment skinning time per frame, checked against a reference skinning.

#include <chrono>
#include <cstdio>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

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
    gp::GarmentSkinner skinner(*body, gp::loadMesh(dataDir() + "/models/" + name + ".obj"));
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

}  // namespace

Command addBenchSkin(CLI::App& bench) {
  struct Options {
    std::string out, bvh = defaultBvh(), map = defaultJointMap(), body = defaultBody();
    int frames = 2000;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = bench.add_subcommand("skin", "Garment skinning time per frame for every shipped garment");
  cmd->add_option("--out", o->out, "output CSV")->required();
  cmd->add_option("--frames", o->frames, "frames to time")->capture_default_str();
  cmd->add_option("--bvh", o->bvh, "motion")->capture_default_str();
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  return {cmd, [o] { benchSkin(o->body, o->bvh, o->map, o->frames, o->out); }};
}

}  // namespace gp::cli
