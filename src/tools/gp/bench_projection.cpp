// gp bench projection: the shipped GCN's garment pushed out of the body (physics/body_projection.h), pose by pose on
// CMU 01_01 on the template body, idle and with one core busy: the GCN's step (the pose opened as the model's truth
// opened its poses, as garment_node does) and the projection's time, how far the projection moves the garment, and
// the share of vertices inside that body before and after it (by a collider of its own, not pinched vertices).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/physics/primitive_collider.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct BenchProjectionOptions {
  std::string out, garment = "long_sleeves", motion = "/usr/share/assimp/models/BVH/01_01.bvh";
  int poses = 600;
  int threads = 1;  ///< of the GCN's pass and the projection at most (the learned-garment issue's budget: one core)
  double clearance_mm = 4.0;
};

/// Vertices of V (the garment at a pose the collider has) inside the body and not pinched.
int insideBody(PrimitiveBodyCollider& collider, const MatrixX3fR& V, MatrixX3dR& scratch) {
  scratch = V.cast<double>();
  collider.selectCandidates(scratch, 0.05, 2);
  int inside = 0;
  for (int i = 0; i < scratch.rows(); ++i) {
    BodyContact c;
    inside += collider.query(i, scratch.row(i).transpose(), c) && !c.pinched && c.distance_m < 0.0;
  }
  return inside;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

void benchProjection(const BenchProjectionOptions& o) {
  if (o.poses < 10) throw InputError("bench projection: --poses must be at least 10");
  auto body_model = std::make_shared<const BodyModel>(loadBodyModel(dataDir() + "/models/mannequin.h5"));
  auto model = std::make_shared<const GcnModel>(loadGcnModel(dataDir() + "/models/" + o.garment + "_gcn.h5"));
  SmplBody body(body_model);
  MotionSourceConfig mc;
  mc.joint_map_path = dataDir() + "/config/joint_maps/cmu.yaml";
  const Motion motion = openMotion(o.motion, body, mc);
  const int n = std::min<int>(o.poses, static_cast<int>(motion.frames.size()));
  const std::string scene = o.garment + "/" + motion.name.substr(motion.name.find_last_of('/') + 1);
  PrimitiveBodyCollider check(shapedPrimitives(body_model->primitives, body.betas()), MannequinConfig().blend_m);
  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm,ms_p99,moved_per_pose,inside_pct,load,threads\n";
  Progress progress("bench projection", 2L * n);
  long done = 0;
  for (const bool busy : {false, true}) {
    GcnPredictorConfig pc;
    pc.threads = o.threads;
    GcnPredictor predictor(model, body, pc);
    BodyProjectionConfig bc;
    bc.clearance_m = 1e-3 * o.clearance_mm;
    BodyProjection projection(body, bc);
    std::vector<double> gcn_ms, projection_ms;
    double moved = 0, inside_before = 0, inside_after = 0, shift_sum = 0, shift_max = 0;
    MatrixX3fR V, P;
    MatrixX3dR scratch;
    withOneCoreBusy(busy, [&] {
      for (int k = 0; k < n; ++k) {
        const SmplPose& pose = motion.frames[k];
        auto t0 = std::chrono::steady_clock::now();
        if (k == 0) {
          predictor.start(pose, V);
        } else {
          predictor.step(pose, V);
        }
        const double step_ms = elapsedMs(t0);
        P = V;
        // The body the garment was predicted for: the pose opened as the model's truth opened its poses.
        const SmplPose& body_pose = predictor.lastPose();
        t0 = std::chrono::steady_clock::now();
        moved += projection.project(body_pose, P, predictor.threadsInUse());
        const double project_ms = elapsedMs(t0);
        if (k >= 5) {  // the first poses size the buffers
          gcn_ms.push_back(step_ms);
          projection_ms.push_back(step_ms + project_ms);
        }
        const auto skinning = body.skeleton(body_pose).skinning;
        check.setPose(skinning);
        check.setPose(skinning);
        inside_before += insideBody(check, V, scratch);
        inside_after += insideBody(check, P, scratch);
        const Eigen::VectorXf shift = (P - V).rowwise().norm();
        shift_sum += shift.mean();
        shift_max = std::max(shift_max, static_cast<double>(shift.maxCoeff()));
        progress.update(++done);
      }
    });
    const double mean_gcn = std::accumulate(gcn_ms.begin(), gcn_ms.end(), 0.0) / gcn_ms.size();
    const double mean_projected =
        std::accumulate(projection_ms.begin(), projection_ms.end(), 0.0) / projection_ms.size();
    const double share = 100.0 / (static_cast<double>(n) * V.rows());
    const char* load = busy ? "one_core_busy" : "idle";
    csv << "gcn," << scene << ',' << V.rows() << ',' << mean_gcn << ",0,0," << percentile(gcn_ms, 0.99) << ",0,"
        << share * inside_before << ',' << load << ',' << o.threads << '\n';
    csv << "gcn_projected_" << o.clearance_mm << "mm," << scene << ',' << V.rows() << ',' << mean_projected << ','
        << 1e3 * shift_sum / n << ',' << 1e3 * shift_max << ',' << percentile(projection_ms, 0.99) << ',' << moved / n
        << ',' << share * inside_after << ',' << load << ',' << o.threads << '\n';
  }
  progress.finish();
  std::printf("%s", csv.str().c_str());
  writeBench(o.out, csv.str());
}

}  // namespace

Command addBenchProjection(CLI::App& bench) {
  auto o = std::make_shared<BenchProjectionOptions>();
  auto* cmd = bench.add_subcommand("projection", "The GCN's garment pushed out of the body: its time, how far it moves "
                                                  "the garment, the vertices inside the body before and after");
  cmd->add_option("--out", o->out, "output CSV (and a PNG beside it)")->required();
  cmd->add_option("--garment", o->garment, "shipped garment (models/<garment>_gcn.h5)")->capture_default_str();
  cmd->add_option("--motion", o->motion, "motion (BVH or procedural:*)")->capture_default_str();
  cmd->add_option("--poses", o->poses, "poses per run")->capture_default_str();
  cmd->add_option("--clearance", o->clearance_mm, "clearance [mm]")->capture_default_str();
  cmd->add_option("--threads", o->threads, "threads of the GCN and the projection at most")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  return {cmd, [o] { benchProjection(*o); }};
}

}  // namespace gp::cli
