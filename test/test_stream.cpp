// The garment stream (garment_node's per-pose work without ROS): restarts, the betas tolerance, skipped poses, and
// no heap allocation per pose once running (malloc is counted: src/tools/malloc_count.h).

#include <cstdlib>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/arm_clearance.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/runtime/garment_stream.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "malloc_count.h"
#include "test_util.h"

namespace {

using gp::tools::allocationsOf;

std::shared_ptr<const gp::GcnModel> shippedModel() {
  static const auto model =
      std::make_shared<const gp::GcnModel>(gp::loadGcnModel(gp_test::sourcePath("models/long_sleeves_gcn.h5")));
  return model;
}

/// The shipped model with its truth's opening of the arms (whether its file has it or not).
std::shared_ptr<const gp::GcnModel> openingModel() {
  static const auto model = [] {
    gp::GcnModel m = *shippedModel();
    m.limbs.arm_m = 0.012;
    return std::make_shared<const gp::GcnModel>(std::move(m));
  }();
  return model;
}

/// A smooth arm swing at time t [s], arms lowered.
gp::SmplPose swing(double t_s) {
  gp::SmplPose p;
  p.pose_rad[3 * 16 + 2] = -0.9 + 0.4 * std::sin(2.0 * t_s);
  p.pose_rad[3 * 17 + 2] = 0.9 - 0.4 * std::sin(2.0 * t_s);
  p.pose_rad[3 * 18 + 1] = -0.6 - 0.5 * std::sin(3.0 * t_s);
  p.trans_m.y() = 1.1;
  return p;
}

TEST(MallocCounter, SeesEigenAndStringAllocations) {
  // The counter itself: a test of "allocates nothing" is only worth what the counter sees.
  EXPECT_GE(allocationsOf([] { Eigen::MatrixXd m(100, 100); m.setZero(); }), 1);
  EXPECT_GE(allocationsOf([] { std::string s(100, 'x'); (void)s; }), 1);
  EXPECT_EQ(allocationsOf([] { Eigen::Matrix3d m = Eigen::Matrix3d::Identity(); (void)m; }), 0);
}

TEST(GarmentStream, APoseThatOnlyMovesAllocatesNothing) {
  const gp::TriangleMesh& garment = gp_test::garment("long_sleeves");
  // Skinning, the GCN, and the GCN pushed out of the body (its second round over a subset of a size of its own
  // each pose: the body's collider must not resize for it).
  for (const int path : {0, 1, 2}) {
    const bool gcn = path > 0;
    gp::GarmentStreamConfig config;
    if (path == 2) config.body_clearance_m = 0.004;
    gp::GarmentStream stream(gp_test::mannequin(), garment, gcn ? openingModel() : nullptr, config);
    gp::MatrixX3fR V;
    gp::MatrixX3dR B;
    for (int k = 0; k < 3; ++k) {  // buffers are sized on the first poses
      ASSERT_EQ(stream.admit(swing(k / 60.0), "", k / 60.0), "");
      stream.predict(V);
      stream.bodyVertices(B);
    }
    for (int k = 3; k < 10; ++k) {
      gp::SmplPose p = swing(k / 60.0);
      p.betas[0] = 1e-3 * ((k % 3) - 1.0);  // a pose estimator's betas noise, inside the tolerance
      const long n = allocationsOf([&] {
        EXPECT_EQ(stream.admit(p, "", k / 60.0), "");
        stream.predict(V);
        stream.bodyVertices(B);
      });
      EXPECT_EQ(n, 0) << (path == 2 ? "projected GCN" : gcn ? "GCN" : "skinning") << " pose " << k;
    }
    EXPECT_EQ(stream.reshapes(), 0) << "betas noise reshaped the body";
    EXPECT_EQ(stream.restarts(), 0);
  }
}

TEST(GarmentStream, BetasBeyondTheToleranceReshapeAndRestart) {
  gp::GarmentStream stream(gp_test::mannequin(), gp_test::garment("long_sleeves"), shippedModel(), {});
  gp::MatrixX3fR V, taller;
  ASSERT_EQ(stream.admit(swing(0), "", 0.0), "");
  stream.predict(V);
  gp::SmplPose p = swing(1 / 60.0);
  p.betas[0] = 2.0;  // 12 % taller
  ASSERT_EQ(stream.admit(p, "", 1 / 60.0), "");
  stream.predict(taller);
  EXPECT_EQ(stream.reshapes(), 1);
  EXPECT_EQ(stream.restarts(), 1);
  EXPECT_EQ(stream.lastRestart(), "body shape changed");
  EXPECT_EQ(stream.pose().betas[0], 2.0);
  EXPECT_GT(taller.col(1).maxCoeff() - V.col(1).maxCoeff(), 0.05) << "the garment did not follow the taller body";
  // Noise around the new shape keeps it.
  p.betas[0] = 2.005;
  ASSERT_EQ(stream.admit(p, "", 2 / 60.0), "");
  stream.predict(V);
  EXPECT_EQ(stream.reshapes(), 1);
  EXPECT_EQ(stream.pose().betas[0], 2.0) << "the pose is used with the body's betas";
  // A tolerance of 0 reshapes on any change.
  gp::GarmentStreamConfig exact;
  exact.betas_tolerance = 0.0;
  gp::GarmentStream strict(gp_test::mannequin(), gp_test::garment("long_sleeves"), nullptr, exact);
  p.betas[0] = 0.0;
  ASSERT_EQ(strict.admit(p, "", 0.0), "");
  strict.predict(V);
  EXPECT_EQ(strict.reshapes(), 0);
  p.betas[0] = 1e-4;
  ASSERT_EQ(strict.admit(p, "", 1 / 60.0), "");
  strict.predict(V);
  EXPECT_EQ(strict.reshapes(), 1);
}

TEST(GarmentStream, TheGcnRestartsWhenTheStreamDoes) {
  gp::GarmentStreamConfig config;
  gp::GarmentStream stream(gp_test::mannequin(), gp_test::garment("long_sleeves"), shippedModel(), config);
  gp::MatrixX3fR V;
  double t = 0.0;
  auto next = [&](gp::SmplPose p, const std::string& id, double dt_s) {
    t += dt_s;
    const std::string why = stream.admit(p, id, t);
    if (why.empty()) stream.predict(V);
    return why;
  };
  for (int k = 0; k < 5; ++k) ASSERT_EQ(next(swing(t), "", 1 / 60.0), "");
  EXPECT_EQ(stream.restarts(), 0) << "the first pose is a start, not a restart";
  ASSERT_EQ(next(swing(t), "", 0.5), "");
  EXPECT_EQ(stream.restarts(), 1);
  EXPECT_EQ(stream.lastRestart().rfind("gap [s] 0.5", 0), 0u) << stream.lastRestart();
  ASSERT_EQ(next(swing(t), "bob", 1 / 60.0), "");
  EXPECT_EQ(stream.lastRestart(), "body_id changed");
  gp::SmplPose far = swing(t);
  far.trans_m.x() += 0.5;
  ASSERT_EQ(next(far, "bob", 1 / 60.0), "");
  EXPECT_EQ(stream.lastRestart().rfind("root jumped [m] 0.5", 0), 0u) << stream.lastRestart();
  EXPECT_EQ(stream.restarts(), 3);
  // A looped bag: two stale poses are rejected, the third starts the new stream.
  EXPECT_NE(next(far, "bob", -10.0), "");
  EXPECT_NE(next(far, "bob", 1 / 60.0), "");
  EXPECT_EQ(next(far, "bob", 1 / 60.0), "");
  EXPECT_EQ(stream.lastRestart(), "stamps went back (a new stream)");
  EXPECT_EQ(stream.restarts(), 4);
  // Poses admitted but not computed (nobody listening) leave a gap the next computed pose restarts over.
  for (int k = 0; k < 30; ++k) ASSERT_EQ(stream.admit(far, "bob", t += 1 / 60.0), "");
  stream.predict(V);
  EXPECT_EQ(stream.restarts(), 5);
  // A restart makes the garment the one a fresh stream gives at that pose.
  gp::GarmentStream fresh(gp_test::mannequin(), gp_test::garment("long_sleeves"), shippedModel(), config);
  gp::MatrixX3fR W;
  ASSERT_EQ(fresh.admit(far, "bob", 0.0), "");
  fresh.predict(W);
  EXPECT_EQ(V, W);
}

TEST(GarmentStream, GivesWhatGpEvalsPathGivesForTheSamePosesAndBetas) {
  // garment_node's per-pose work against predictSequence (gp eval's path: the poses opened as the truth opened
  // them, not opened again) on a body made at the stream's betas: equal to the bit, and the body shown is the body
  // predicted for. Betas inside the tolerance catch a first pose that keeps the template; broad betas catch a
  // garment bound at the shaped body on one side only; both catch another start rule (an extra step at the first
  // pose) and a reset that leaves the state of the previous stream; the arms swung into the torso catch a stream
  // that does not open the poses as the model's truth did.
  gp::Betas small = gp::Betas::Zero();
  small[0] = 0.008;
  small[2] = -0.006;
  for (const gp::Betas& betas : {small, gp::datasetBodyShape(1)}) {
    gp::GarmentStream stream(gp_test::mannequin(), gp_test::garment("long_sleeves"), openingModel(), {});
    gp::SmplBody body(gp_test::mannequin());
    body.setShape(betas);
    std::vector<gp::SmplPose> truth_poses;
    std::vector<gp::MatrixX3fR> streamed(40);
    gp::MatrixX3dR shown, expected_body;
    int opened = 0;
    for (int k = 0; k < 40; ++k) {
      gp::SmplPose p = swing(k / 30.0);
      p.pose_rad[3 * 16 + 2] -= 0.65;  // the arms down into the torso
      p.pose_rad[3 * 17 + 2] += 0.65;
      p.betas = betas;
      truth_poses.push_back(gp::openLimbs(body, p, openingModel()->limbs));
      opened += truth_poses.back().pose_rad != p.pose_rad;
      ASSERT_EQ(stream.admit(p, "", k / 30.0), "");
      stream.predict(streamed[k]);
    }
    ASSERT_GT(opened, 20) << "the arms are clear of the torso";
    stream.bodyVertices(shown);
    body.posedVertices(truth_poses.back(), body.skeleton(truth_poses.back()), expected_body);
    EXPECT_EQ(shown, expected_body) << "the body shown is not the one predicted for";
    gp::GcnPredictorConfig eval_config;
    eval_config.open_limbs = false;
    gp::GcnPredictor eval_path(openingModel(), body, eval_config);
    std::vector<gp::MatrixX3fR> expected;
    gp::predictSequence(eval_path, truth_poses, expected);
    for (int k = 0; k < 40; ++k) ASSERT_EQ(streamed[k], expected[k]) << "betas[0] " << betas[0] << ", pose " << k;
    EXPECT_GT((expected.back() - eval_path.skinned()).cwiseAbs().maxCoeff(), 1e-3f) << "the GCN adds nothing";
  }
}

TEST(GarmentStream, RejectsAModelForAnotherGarmentAndBadConfigs) {
  try {
    gp::GarmentStream s(gp_test::mannequin(), gp_test::garment("trousers"), shippedModel(), {}, "garment trousers.obj",
                        "model long_sleeves_gcn.h5");
    FAIL() << "accepted the shirt's model for the trousers";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trousers.obj"), std::string::npos) << e.what();
  }
  gp::GarmentStreamConfig bad;
  bad.betas_tolerance = -1;
  EXPECT_THROW(gp::GarmentStream(gp_test::mannequin(), gp_test::garment("trousers"), nullptr, bad), gp::InputError);
}

}  // namespace
