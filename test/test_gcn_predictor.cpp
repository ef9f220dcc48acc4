// The GCN at run time (gcn_predictor.h): the shipped and random models on shaped bodies, recent motion, threads,
// the fallback to skinning, the projection out of the body, and the packed layers of its fused pass.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/arm_clearance.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/core/learn/gcn/packed_dense.h"
#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/util/error.h"
#include "gcn_fixtures.h"
#include "test_util.h"

namespace {

using gp::MatrixX3fR;
using gp::MatrixXfR;

/// A dataset of no files with one walk of `frames` frames on `body` (a body of gp_test::mannequin(); its shape in
/// every pose), the physics being the skinned garment: what training's rollout and the run-time predictor are
/// compared on (models without state).
struct SkinnedWalk {
  gp::GcnDataset data;
  gp::GcnSequence seq;
};

SkinnedWalk skinnedWalk(const gp::SmplBody& body, const gp::TriangleMesh& mesh, double fps, int frames) {
  SkinnedWalk w;
  w.data.garment = mesh;
  w.data.multiprecision = false;
  w.data.fps = fps;
  w.data.rest_relative = gp::restRelativeToPelvis(body.model(), mesh);
  w.seq.poses = walkPoses(frames, 1.0);
  for (gp::SmplPose& p : w.seq.poses) p.betas = body.betas();
  w.seq.body = std::make_shared<const gp::BodyFrameMaker>(gp_test::mannequin(), mesh, body.betas());
  gp::BodyFrame frame;
  for (int t = 0; t < w.seq.frames(); ++t) {
    w.seq.bodyFrame(t, frame);
    w.seq.physics.push_back(frame.skinned_m);
  }
  return w;
}

TEST(GcnPredictor, ExplodingPredictionFallsBackToSkinningAndReseeds) {
  const gp::TriangleMesh mesh = chestSheet(10);
  gp::GcnModel m = randomModel(mesh, 30, 4);
  m.output_scale = Eigen::Vector3f::Constant(1e3f);  // every step moves the cloth by metres
  gp::SmplBody body(gp_test::mannequin());
  gp::GcnPredictor predictor(std::make_shared<const gp::GcnModel>(m), body);
  const std::vector<gp::SmplPose> poses = walkPoses(5, 1.0);
  MatrixX3fR V;
  predictor.reset(poses[0]);
  EXPECT_FALSE(predictor.step(poses[1], V));
  EXPECT_EQ(V, predictor.skinned()) << "a rejected frame shows the skinned garment";
  // A sane model keeps its prediction.
  gp::GcnModel calm = randomModel(mesh, 30, 4);
  calm.output_scale = Eigen::Vector3f::Constant(1e-3f);
  gp::GcnPredictor ok(std::make_shared<const gp::GcnModel>(calm), body);
  ok.reset(poses[0]);
  EXPECT_TRUE(ok.step(poses[1], V));
  EXPECT_GT((V - ok.skinned()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((V - ok.skinned()).rowwise().norm().maxCoeff(), 0.05f);
}

TEST(GcnPredictor, RunsTheModelOnAShapedBodyAsTrainingDid) {
  // Training's rollout (rolloutGcn from frame 0, on the dataset's features) and the run-time path (predictSequence,
  // what gp eval and garment_node run) must give the same garment from the same start, state fed back, on a body of
  // another shape than the template: the run time once took the rest positions relative to the shaped body's
  // pelvis, training relative to the template's; and the two once started differently (the physics state against
  // one extra step at the first pose).
  const gp::TriangleMesh mesh = chestSheet(8);
  const auto model = std::make_shared<const gp::GcnModel>(randomModel(mesh, 16, 8));
  gp::SmplBody body(gp_test::mannequin());
  gp::Betas betas = gp::datasetBodyShape(1);
  body.setShape(betas);
  gp::SmplBody template_body(gp_test::mannequin());
  ASSERT_GT((body.restJoints().row(0) - template_body.restJoints().row(0)).norm(), 0.005) << "the shape moves the pelvis";
  const SkinnedWalk w = skinnedWalk(body, mesh, model->fps, 8);
  const gp::GcnSequence& seq = w.seq;
  std::vector<MatrixX3fR> trained, run;
  gp::rolloutGcn(*model, w.data, seq, 0, trained);
  gp::GcnPredictor predictor(model, body);
  EXPECT_EQ(gp::predictSequence(predictor, seq.poses, run), 0);
  ASSERT_EQ(run.size(), trained.size());
  gp::BodyFrame first, last;
  seq.bodyFrame(0, first);
  seq.bodyFrame(seq.frames() - 1, last);
  EXPECT_EQ(run[0], first.skinned_m) << "the start is the skinned garment";
  for (size_t t = 1; t < seq.poses.size(); ++t) {
    EXPECT_LT((run[t] - trained[t]).cwiseAbs().maxCoeff(), 1e-6f) << "frame " << t;
  }
  EXPECT_GT((run.back() - last.skinned_m).cwiseAbs().maxCoeff(), 1e-4f) << "the model adds nothing";
}

TEST(GcnPredictor, OpensEveryPoseAsItsTruthOpenedThePosesItWasTrainedOn) {
  // A model whose truth kept the arms 12 mm off the torso (GcnModel::limbs), fed walking poses whose arms hang into
  // the torso: its garment is the one a predictor told the poses are the truth's gives for the opened poses (what
  // gp eval feeds), and the body it was predicted for is that pose. Fails on a predictor that predicts for the
  // pose as it comes (garment_node then showed a garment for another body than the one gp eval scored), and on
  // one that opens the pose for the network's joints but skins the garment at the pose as it came.
  gp::SmplBody body(gp_test::mannequin());
  // A sheet in front of the left upper arm (bound to it: the shoulder's turn carries it).
  const Eigen::Vector3d shoulder = body.restJoints().row(16).transpose();
  const gp::TriangleMesh mesh = gp::makeGrid(8, 4, 0.2, 0.06, shoulder + Eigen::Vector3d(0.05, -0.03, 0.06),
                                             Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  gp::GcnModel m = randomModel(mesh, 16, 8);
  m.limbs.arm_m = 0.012;
  const auto model = std::make_shared<const gp::GcnModel>(m);
  std::vector<gp::SmplPose> poses = walkPoses(6, 1.0), opened;
  for (gp::SmplPose& p : poses) {
    p.pose_rad.segment<3>(3 * 16) = Eigen::Vector3d(0, 0, -1.45);
    p.pose_rad.segment<3>(3 * 17) = Eigen::Vector3d(0, 0, 1.45);
    opened.push_back(gp::openLimbs(body, p, m.limbs));
  }
  ASSERT_GT((opened[0].pose_rad - poses[0].pose_rad).cwiseAbs().maxCoeff(), 0.05) << "the arms are clear already";
  gp::GcnPredictorConfig truth_poses;
  truth_poses.open_limbs = false;
  gp::GcnPredictor live(model, body), offline(model, body, truth_poses), as_they_come(model, body, truth_poses);
  std::vector<MatrixX3fR> a, b, c;
  gp::predictSequence(live, poses, a);
  gp::predictSequence(offline, opened, b);
  gp::predictSequence(as_they_come, poses, c);
  for (size_t t = 0; t < poses.size(); ++t) EXPECT_EQ(a[t], b[t]) << "frame " << t;
  EXPECT_GT((a.back() - c.back()).rowwise().norm().maxCoeff(), 0.01f) << "the opening moves the sleeve by little";
  EXPECT_EQ(live.lastPose().pose_rad, opened.back().pose_rad);
  EXPECT_EQ(live.opened(poses[2]).pose_rad, opened[2].pose_rad);
  EXPECT_EQ(offline.opened(poses[2]).pose_rad, poses[2].pose_rad);
}

TEST(GcnPredictor, FeedsTheRecentMotionAsTrainingDoes) {
  // The predictor keeps the last frames' joints in a ring; training reads them from the recorded sequence, clamped
  // to its first frame. Over a walk longer than the ring (lags 2 and 5 frames) both must give the same garment:
  // a ring that is read after it is written, or off by a frame, does not.
  const gp::TriangleMesh mesh = chestSheet(8);
  gp::GcnModel m = randomModel(mesh, 16, 8, {2, 5});
  m.garment_scale.head(6).setZero();
  m.pose_encoder[0].W.rightCols(gp::gcnHistoryInputs(m.config)) *= 10.0f;  // so the history shows in the garment
  gp::SmplBody body(gp_test::mannequin());
  const SkinnedWalk w = skinnedWalk(body, mesh, m.fps, 16);
  const gp::GcnDataset& data = w.data;
  const gp::GcnSequence& seq = w.seq;
  std::vector<MatrixX3fR> trained, shifted;
  gp::rolloutGcn(m, data, seq, 0, trained);
  // The history is seen: the same model with lags 3 and 5 (the same inputs' width, one lag a frame off) predicts
  // another garment, by more than ten times the tolerance the predictor is held to below.
  gp::GcnModel other = m;
  other.config.history_lags = {3, 5};
  gp::rolloutGcn(other, data, seq, 0, shifted);
  EXPECT_GT((shifted.back() - trained.back()).cwiseAbs().maxCoeff(), 1e-5f);
  gp::GcnPredictor predictor(std::make_shared<const gp::GcnModel>(m), body);
  std::vector<MatrixX3fR> run;
  for (int pass = 0; pass < 2; ++pass) {  // the second after the first: the start makes the ring forget it
    gp::predictSequence(predictor, seq.poses, run);
    for (size_t t = 1; t < seq.poses.size(); ++t) {
      EXPECT_LT((run[t] - trained[t]).cwiseAbs().maxCoeff(), 1e-6f) << "pass " << pass << ", frame " << t;
    }
  }
}

TEST(GcnPredictor, TheGarmentDoesNotDependOnTheThreadCount) {
  const gp::TriangleMesh mesh = chestSheet(24);  // several row blocks of the fused pass
  const auto m = std::make_shared<const gp::GcnModel>(randomModel(mesh, 30, 6));
  gp::SmplBody body(gp_test::mannequin());
  gp::GcnPredictorConfig one, adaptive;
  adaptive.threads = 2;
  gp::GcnPredictor a(m, body, one), b(m, body, adaptive);
  const std::vector<gp::SmplPose> poses = walkPoses(40, 1.0);
  MatrixX3fR Va, Vb;
  a.reset(poses[0]);
  b.reset(poses[0]);
  int on_two = 0;
  for (size_t t = 1; t < poses.size(); ++t) {
    on_two += b.threadsInUse() == 2 ? 1 : 0;
    a.step(poses[t], Va);
    b.step(poses[t], Vb);
    ASSERT_EQ(Va, Vb) << "step " << t;
  }
  EXPECT_GE(on_two, 2);  // the first steps always run on two
}

// A body that stops moving gets, step after step, the garment its pose gives once the frames and lags read are all
// that pose: the reuse must give those bits. Fails if the last garment is reused before the velocity or a lag has
// settled (too early by one step is enough), for a model that reads its state or predicts its change, or if it never
// reuses.
TEST(GcnPredictor, AStillBodyGetsTheGarmentItWouldHaveComputedWithoutComputingIt) {
  const gp::TriangleMesh mesh = chestSheet(8);
  gp::SmplBody body(gp_test::mannequin());
  std::vector<gp::SmplPose> poses = walkPoses(10, 1.0);
  const std::vector<gp::SmplPose> more = walkPoses(16, 1.0);
  poses.insert(poses.end(), 12, poses.back());  // standing still: the same pose 13 times in a row
  poses.insert(poses.end(), more.begin() + 10, more.end());
  struct Case {
    std::vector<int> lags;
    bool stateful, delta;
    long reused;  // steps 4-13 (7-13 with a lag of 5) of the still pose
  };
  for (const Case& c : {Case{{}, false, false, 10}, Case{{2, 5}, false, false, 7}, Case{{}, true, false, 0},
                        Case{{}, false, true, 0}}) {
    gp::GcnModel m = randomModel(mesh, 16, 9, c.lags);
    if (!c.stateful) m.garment_scale.head(6).setZero();
    m.config.delta_output = c.delta;
    if (!c.lags.empty()) m.pose_encoder[0].W.rightCols(gp::gcnHistoryInputs(m.config)) *= 10.0f;
    const auto model = std::make_shared<const gp::GcnModel>(m);
    gp::GcnPredictorConfig computing;
    computing.reuse_still = false;
    gp::GcnPredictor reusing(model, body), reference(model, body, computing);
    std::vector<MatrixX3fR> got, want;
    gp::predictSequence(reusing, poses, got);
    gp::predictSequence(reference, poses, want);
    for (size_t t = 0; t < poses.size(); ++t) ASSERT_EQ(got[t], want[t]) << "frame " << t << ", lags " << c.lags.size();
    EXPECT_EQ(reusing.reused(), c.reused) << "lags " << c.lags.size() << ", stateful " << c.stateful;
    EXPECT_EQ(reference.reused(), 0);
    if (c.reused > 0) EXPECT_NE(got[11], got[10]) << "the pose held still must change the garment at first";
  }
}

TEST(GcnPredictor, TheProjectionPushesWhatIsInsideTheBodyOutAndLeavesTheRest) {
  // The shipped shirt with the arms lowered onto the torso: the network alone leaves vertices inside. With
  // body_clearance_m the vertices inside end outside (checked by a collider of its own, which chooses its
  // candidate parts afresh), nearly all at the clearance; a vertex already clear is not touched.
  auto model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(gp_test::sourcePath("models/long_sleeves_gcn.h5")));
  gp::SmplBody body(gp_test::mannequin());
  gp::GcnPredictorConfig with;
  with.body_clearance_m = 0.004;
  gp::GcnPredictor plain(model, body), projected(model, body, with);
  gp::SmplPose pose;
  pose.pose_rad[3 * 16 + 2] = -1.1;
  pose.pose_rad[3 * 17 + 2] = 1.1;
  pose.pose_rad[3 * 18 + 1] = -0.8;
  MatrixX3fR A, B;
  for (gp::GcnPredictor* p : {&plain, &projected}) p->reset(pose);
  plain.step(pose, A);
  projected.step(pose, B);
  auto collider = gp::makeBodyCollider(body);
  const auto skinning = body.skeleton(pose).skinning;
  collider->setPose(skinning);
  collider->setPose(skinning);
  auto distances = [&](const MatrixX3fR& V) {
    const gp::MatrixX3dR X = V.cast<double>();
    collider->selectCandidates(X, 0.05);
    std::vector<double> d(X.rows(), 1.0);  // 1 m: no part near, or pinched between two
    for (int i = 0; i < X.rows(); ++i) {
      gp::BodyContact c;
      if (collider->query(i, X.row(i).transpose(), c) && !c.pinched) d[i] = c.distance_m;
    }
    return d;
  };
  const std::vector<double> before = distances(A), after = distances(B);
  int inside_before = 0, inside_after = 0, moved = 0, at_clearance = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    inside_before += before[i] < 0 ? 1 : 0;
    inside_after += after[i] < 0 ? 1 : 0;
    if (before[i] >= 0.004 && before[i] < 1.0) EXPECT_EQ(A.row(i), B.row(i)) << "vertex " << i << " was clear but moved";
    if (A.row(i) != B.row(i)) {
      ++moved;
      at_clearance += after[i] > 0.003 ? 1 : 0;
    }
  }
  EXPECT_GT(inside_before, 100) << "the pose does not test the projection";
  EXPECT_LE(inside_after, inside_before / 100) << inside_before << " inside before";
  EXPECT_GE(at_clearance, 0.95 * moved);
  EXPECT_EQ(moved, projected.lastProjected());
}

}  // namespace

TEST(PackedDense, MatchesTheLayerOnRunsOfColumnsWithRowBiasAndPadding) {
  // 13 outputs (padded to 16, a tile of two vectors), inputs from two runs, one of them picked columns; every row
  // count from 0 to 9 (the register tiles' remainders); a narrow output buffer and a padded one.
  const MatrixXfR W = MatrixXfR::Random(13, 7);
  const Eigen::VectorXf b = Eigen::VectorXf::Random(13), scale = Eigen::VectorXf::Random(13);
  const MatrixXfR A = MatrixXfR::Random(9, 5), B = MatrixXfR::Random(9, 3);
  const std::vector<int> picked = {4, 0, 2};  // A's columns 4, 0, 2 then B's 0..2 meet W's 0..5 in this order
  const gp::PackedDense l = gp::packDense(W, b, {3, 0, 5, 1, 2, 6}, scale);
  ASSERT_EQ(l.padded, 16);
  EXPECT_THROW(gp::packDense(W, b, {0, 7}), gp::InputError);  // W has 7 columns: 7 is none of them
  const MatrixXfR row_bias = MatrixXfR::Random(9, 16);
  const gp::DenseInput in[2] = {{A.data(), 5, 3, picked.data()}, {B.data(), 3, 3}};
  for (int rows = 0; rows <= 9; ++rows) {
    MatrixXfR Y_narrow = MatrixXfR::Constant(9, 13, 7.0f), Y_padded = MatrixXfR::Constant(9, 16, 7.0f);
    gp::denseForward(l, in, 2, 0, rows, nullptr, row_bias.data(), Y_narrow.data(), 13, true, 0.1f);
    gp::denseForward(l, in, 2, 0, rows, nullptr, nullptr, Y_padded.data(), 16, false, 0.1f);
    for (int r = 0; r < 9; ++r) {
      Eigen::VectorXf x(7);  // by W's column: what the runs put there; column 4 is never read
      x << A(r, 0), B(r, 0), B(r, 1), A(r, 4), 0.0f, A(r, 2), B(r, 2);
      const Eigen::VectorXf y = (W * x + b).cwiseProduct(scale);
      const Eigen::VectorXf biased = y + row_bias.row(r).head(13).transpose();
      const Eigen::VectorXf activated = biased.cwiseMax(0.1f * biased);
      for (int o = 0; o < 13; ++o) {
        EXPECT_NEAR(Y_narrow(r, o), r < rows ? activated[o] : 7.0f, 1e-5f) << rows << " rows, row " << r;
        EXPECT_NEAR(Y_padded(r, o), r < rows ? y[o] : 7.0f, 1e-5f) << rows << " rows, row " << r;
      }
      for (int o = 13; o < 16; ++o) EXPECT_EQ(Y_padded(r, o), r < rows ? 0.0f : 7.0f);
    }
  }
}
