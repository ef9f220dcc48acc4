// gp bench stream: garment_node's per-pose work (core GarmentStream: validation, reshaping, the GCN or skinning)
// timed pose by pose on CMU 01_01, idle and with one core busy, with the heap allocations it makes per pose and the
// error it costs: each stream against the same method fed the same poses without betas noise (0 by definition for
// the rows without noise). Also the skinner on a body with pose blend shapes (the official SMPL path), its error
// against the garment anchored on the whole blended body, and the whole body's blend that the body marker computes
// (the reference itself: 0).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <sstream>

#include "../malloc_count.h"
#include "commands.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/runtime/garment_stream.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct BenchStreamOptions {
  std::string out, garment = "long_sleeves", motion = "/usr/share/assimp/models/BVH/01_01.bvh";
  int poses = 600;
  double jitter = 1e-3;  ///< betas noise of a pose estimator (uniform, +-) [unitless]
};

struct Timing {
  double mean_ms = 0, p99_ms = 0, max_ms = 0, allocations = 0;
};

Timing summarize(std::vector<double> ms, long allocations) {
  Timing t;
  for (const double x : ms) t.mean_ms += x / ms.size();
  std::sort(ms.begin(), ms.end());
  t.p99_ms = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  t.max_ms = ms.back();
  t.allocations = static_cast<double>(allocations) / ms.size();
  return t;
}

void benchStream(const BenchStreamOptions& o) {
  if (o.poses < 10) throw InputError("bench stream: --poses must be at least 10");
  auto body = std::make_shared<const BodyModel>(loadBodyModel(dataDir() + "/models/mannequin.h5"));
  const TriangleMesh garment = loadMesh(dataDir() + "/models/" + o.garment + ".obj");
  auto model = std::make_shared<const GcnModel>(loadGcnModel(dataDir() + "/models/" + o.garment + "_gcn.h5"));
  SmplBody shaped(body);
  MotionSourceConfig mc;
  mc.joint_map_path = dataDir() + "/config/joint_maps/cmu.yaml";
  const Motion motion = openMotion(o.motion, shaped, mc);
  const int n = std::min<int>(o.poses, static_cast<int>(motion.frames.size()));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-o.jitter, o.jitter);
  std::vector<SmplPose> noisy(motion.frames.begin(), motion.frames.begin() + n);
  for (SmplPose& p : noisy) {
    for (int k = 0; k < kNumBetas; ++k) p.betas[k] += u(rng);
  }
  const std::string scene = o.garment + "/" + motion.name.substr(motion.name.find_last_of('/') + 1);

  std::ostringstream csv;
  csv << "method,scene,vertices,ms_per_frame,mean_error_mm,max_error_mm,ms_p99,ms_max,allocations_per_pose,"
         "reshapes,restarts,poses,load\n";
  // still: every pose the motion's first (a body standing still), the reference computing every one of them.
  struct Case {
    std::string name;
    bool gcn, jitter;
    double tolerance;
    bool still = false;
  };
  const std::vector<Case> cases = {
      {"skinning", false, false, 0.01}, {"skinning_betas_noise_reshape_always", false, true, 0.0},
      {"skinning_betas_noise_tolerance_0.01", false, true, 0.01}, {"gcn", true, false, 0.01},
      {"gcn_betas_noise_reshape_always", true, true, 0.0}, {"gcn_betas_noise_tolerance_0.01", true, true, 0.01},
      {"gcn_still", true, false, 0.01, true}};
  Progress progress("bench stream", static_cast<long>(2 * cases.size() + 2));
  long done = 0;
  for (const bool busy : {false, true}) {
    for (const Case& c : cases) {
      GarmentStreamConfig config;
      config.betas_tolerance = c.tolerance;
      config.max_gap_s = 1.0;  // the poses are timed back to back, not at the file's rate
      GarmentStream stream(body, garment, c.gcn ? model : nullptr, config);
      GarmentStreamConfig reference_config = config;
      reference_config.reuse_still = !c.still;
      GarmentStream reference(body, garment, c.gcn ? model : nullptr, reference_config);  // the poses without noise
      MatrixX3fR V, R;
      std::vector<double> ms;
      long allocations = 0;
      double err_sum = 0, err_max = 0;
      withOneCoreBusy(busy, [&] {
        for (int k = 0; k < n; ++k) {
          const double stamp = k / motion.fps;
          const auto t0 = std::chrono::steady_clock::now();
          tools::startCountingAllocations();
          const SmplPose& pose = c.still ? motion.frames[0] : motion.frames[k];
          const std::string why = stream.admit(c.jitter ? noisy[k] : pose, "", stamp);
          if (why.empty()) stream.predict(V);
          const long a = tools::stopCountingAllocations();
          const double t = elapsedMs(t0);
          if (!why.empty()) throw InputError("bench stream: pose " + std::to_string(k) + " rejected: " + why);
          if (k >= 5) {  // the first poses size the buffers
            ms.push_back(t);
            allocations += a;
          }
          reference.admit(pose, "", stamp);
          reference.predict(R);
          const Eigen::VectorXf d = (V - R).rowwise().norm();
          err_sum += d.mean() / n;
          err_max = std::max(err_max, static_cast<double>(d.maxCoeff()));
        }
      });
      const Timing t = summarize(ms, allocations);
      csv << c.name << ',' << scene << ',' << stream.mesh().V.rows() << ',' << t.mean_ms << ',' << 1e3 * err_sum << ','
          << 1e3 * err_max << ',' << t.p99_ms << ',' << t.max_ms << ',' << t.allocations << ',' << stream.reshapes()
          << ',' << stream.restarts() << ',' << ms.size() << ',' << (busy ? "one_core_busy" : "idle") << '\n';
      progress.update(++done);
    }
    // Pose blend shapes (the mannequin given random ones, as a real SMPL has): the garment skinner blends only the
    // body vertices under the garment; the body marker blends the whole body.
    auto blended = std::make_shared<BodyModel>(*body);
    std::mt19937 brng(2);
    std::uniform_real_distribution<double> bu(-0.002, 0.002);
    blended->posedirs = Eigen::MatrixXd::NullaryExpr(3 * blended->numVertices(), kPoseFeatureDim, [&] { return bu(brng); });
    SmplBody blend_body(blended);
    GarmentSkinner skinner(blend_body, garment);
    MatrixX3fR V;
    MatrixX3dR B, B_rest, G(garment.V.rows(), 3), R(garment.V.rows(), 3);
    std::vector<double> skin_ms, body_ms;
    long skin_alloc = 0, body_alloc = 0;
    double err_sum = 0, err_max = 0;
    const GarmentBinding& bind = skinner.binding();
    const MatrixX3iR& faces = blended->faces;
    withOneCoreBusy(busy, [&] {
      for (int k = 0; k < n; ++k) {
        const Skeleton s = blend_body.skeleton(motion.frames[k]);
        auto t0 = std::chrono::steady_clock::now();
        tools::startCountingAllocations();
        skinner.skin(motion.frames[k], s, V);
        long a = tools::stopCountingAllocations();
        const double skin_t = elapsedMs(t0);
        t0 = std::chrono::steady_clock::now();
        tools::startCountingAllocations();
        blend_body.posedVertices(motion.frames[k], s, B);
        const long b = tools::stopCountingAllocations();
        const double body_t = elapsedMs(t0);
        // Its error: against the garment anchored on the whole blended body, then skinned (untimed).
        B_rest = blend_body.restVertices();
        blend_body.addPoseBlendShapes(motion.frames[k], B_rest);
        for (int i = 0; i < G.rows(); ++i) {
          G.row(i) = bind.offset_m.row(i);
          for (int c = 0; c < 3; ++c) G.row(i) += bind.barycentric(i, c) * B_rest.row(faces(bind.body_face[i], c));
        }
        skinLinearBlend(G, bind.weights, s.skinning, R);
        const Eigen::VectorXd d = (V.cast<double>() - R).rowwise().norm();
        err_sum += d.mean() / n;
        err_max = std::max(err_max, d.maxCoeff());
        if (k >= 5) {
          skin_ms.push_back(skin_t);
          body_ms.push_back(body_t);
          skin_alloc += a;
          body_alloc += b;
        }
      }
    });
    const char* load = busy ? "one_core_busy" : "idle";
    const Timing ts = summarize(skin_ms, skin_alloc), tb = summarize(body_ms, body_alloc);
    csv << "skinning_pose_blend_shapes," << scene << ',' << garment.V.rows() << ',' << ts.mean_ms << ',' << 1e3 * err_sum
        << ',' << 1e3 * err_max << ',' << ts.p99_ms << ',' << ts.max_ms << ',' << ts.allocations << ",0,0," << skin_ms.size() << ',' << load << '\n';
    csv << "body_marker_pose_blend_shapes," << scene << ',' << blended->numVertices() << ',' << tb.mean_ms << ",0,0,"
        << tb.p99_ms << ',' << tb.max_ms << ',' << tb.allocations << ",0,0," << body_ms.size() << ',' << load << '\n';
    done += 1;
    progress.update(done);
  }
  progress.finish();
  std::printf("%s", csv.str().c_str());
  writeBench(o.out, csv.str());
}

}  // namespace

Command addBenchStream(CLI::App& bench) {
  auto o = std::make_shared<BenchStreamOptions>();
  auto* cmd = bench.add_subcommand("stream", "garment_node's per-pose work: time, allocations and error per pose, "
                                              "with and without betas noise, idle and with one core busy");
  cmd->add_option("--out", o->out, "output CSV (and a PNG beside it)")->required();
  cmd->add_option("--garment", o->garment, "shipped garment (models/<garment>.obj and <garment>_gcn.h5)")
      ->capture_default_str();
  cmd->add_option("--motion", o->motion, "motion (BVH or procedural:*)")->capture_default_str();
  cmd->add_option("--poses", o->poses, "poses per run")->capture_default_str();
  cmd->add_option("--jitter", o->jitter, "betas noise amplitude")->capture_default_str();
  return {cmd, [o] { benchStream(*o); }};
}

}  // namespace gp::cli
