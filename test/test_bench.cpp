// The bench library: the error figures every gp eval row is made of.

#include <gtest/gtest.h>

#include <vector>

#include "garment_prediction/bench/garment_errors.h"
#include "garment_prediction/bench/nearest_frame_oracle.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/mesh/self_intersection.h"
#include "garment_prediction/core/util/error.h"
#include "gcn_fixtures.h"
#include "test_util.h"

namespace {

using gp::MatrixX3fR;

/// T frames of n vertices on a line along x, 1 cm apart.
std::vector<MatrixX3fR> lineFrames(int T, int n) {
  MatrixX3fR X = MatrixX3fR::Zero(n, 3);
  for (int i = 0; i < n; ++i) X(i, 0) = 0.01f * i;
  return std::vector<MatrixX3fR>(T, X);
}

}  // namespace

TEST(GarmentErrors, ScoresFromTheFirstMotionFrameWithTheFramesAligned) {
  // pred[t] is truth[1 + t] moved 3 mm in y, except the pre-roll's frames (t < skip: 100 mm off, not scored) and
  // one vertex of one scored frame, 23 mm off. Fails if the pre-roll is scored, the frames are misaligned
  // (pred[t] against truth[t]), the p99 is the max, or the worst frame is not a frame's mean.
  const int T = 60, n = 200;
  const size_t first = 1, skip = 10;
  std::vector<MatrixX3fR> truth = lineFrames(T + 1, n);
  for (int t = 0; t <= T; ++t) truth[t].col(2).setConstant(0.5f * t);  // each frame elsewhere: alignment matters
  std::vector<MatrixX3fR> pred(truth.begin() + 1, truth.end());
  for (int t = 0; t < T; ++t) pred[t].col(1).array() += t < static_cast<int>(skip) ? 0.1f : 0.003f;
  pred[30](7, 1) += 0.02f;
  const gp::GarmentErrors e = gp::garmentErrors(pred, truth, first, skip);
  const double scored = (T - skip) * n;
  EXPECT_NEAR(e.mean_mm, 3.0 + 20.0 / scored, 1e-3);
  EXPECT_NEAR(e.p99_mm, 3.0, 1e-3);
  EXPECT_NEAR(e.max_mm, 23.0, 1e-3);
  EXPECT_NEAR(e.worst_frame_mm, 3.0 + 20.0 / n, 1e-3);
  EXPECT_NEAR(e.last_tenth_mm, 3.0, 1e-3);
  EXPECT_EQ(e.high_mm, 0.0) << "no labels";
  // High-region labels: the 23 mm vertex and one other, the rest low.
  std::vector<gp::Region> labels(n, gp::Region::kLow);
  labels[7] = labels[8] = gp::Region::kHigh;
  EXPECT_NEAR(gp::garmentErrors(pred, truth, first, skip, labels).high_mm, 3.0 + 20.0 / (2 * (T - skip)), 1e-3);
}

TEST(GarmentErrors, SelfIntersectionsAreCountedOnEveryTwentiethScoredFrame) {
  // Two sheets, the second dropped through the first on the scored frames 20 and 60 after skip (of 0, 20, 40, 60,
  // 80: mean 2/5 of the crossing's pairs, most all of them), and in the pre-roll (never counted). Fails if the
  // pre-roll counts or frames are sampled from 0 rather than from skip.
  gp::TriangleMesh two = gp::makeGrid(4, 4, 0.1, 0.1, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitX(),
                                      Eigen::Vector3d::UnitZ());
  const gp::TriangleMesh upper = gp::makeGrid(4, 4, 0.1, 0.1, Eigen::Vector3d(0.013, 0.01, 0.017),
                                              Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const Eigen::Index nv = two.V.rows(), nf = two.F.rows();
  two.V.conservativeResize(2 * nv, 3);
  two.V.bottomRows(nv) = upper.V;
  two.F.conservativeResize(2 * nf, 3);
  two.F.bottomRows(nf) = upper.F.array() + static_cast<int>(nv);
  gp::MatrixX3dR crossed = two.V;
  for (Eigen::Index i = nv; i < 2 * nv; ++i) crossed(i, 1) = -0.01 + 0.006 * static_cast<double>(i % 4);
  const long pairs = gp::countSelfIntersections(crossed, two.F);
  ASSERT_GT(pairs, 0);
  ASSERT_EQ(gp::countSelfIntersections(two.V, two.F), 0);
  const size_t skip = 7;
  std::vector<MatrixX3fR> X(skip + 100, two.V.cast<float>());
  for (size_t t : {size_t(0), skip + 20, skip + 60}) X[t] = crossed.cast<float>();
  gp::GarmentErrors e;
  gp::addSelfIntersections(X, skip, two, e);
  EXPECT_DOUBLE_EQ(e.self_pairs_mean, 2.0 * pairs / 5.0);
  EXPECT_DOUBLE_EQ(e.self_pairs_max, static_cast<double>(pairs));
}

TEST(GarmentErrors, StrainErrorIsTheMeanDifferenceOfEdgeStrainAgainstTheRestLengths) {
  // A strip of triangles; the truth stretched 20 % in every direction, the prediction 30 %: every edge's strain is
  // 10 points of its rest length off, 10 %. Fails if the strain is taken against the truth's lengths (8.3 %), if
  // edges are left out or counted unevenly, or if frames before skip count.
  gp::TriangleMesh mesh;
  const int cols = 6;
  mesh.V.resize(2 * cols, 3);
  for (int i = 0; i < cols; ++i) {
    mesh.V.row(2 * i) << 0.01 * i, 0.0, 0.0;
    mesh.V.row(2 * i + 1) << 0.01 * i, 0.01, 0.0;
  }
  mesh.F.resize(2 * (cols - 1), 3);
  for (int i = 0; i + 1 < cols; ++i) {
    mesh.F.row(2 * i) << 2 * i, 2 * i + 2, 2 * i + 1;
    mesh.F.row(2 * i + 1) << 2 * i + 1, 2 * i + 2, 2 * i + 3;
  }
  const MatrixX3fR rest = mesh.V.cast<float>();
  const std::vector<MatrixX3fR> truth(21, MatrixX3fR(1.2f * rest));
  std::vector<MatrixX3fR> pred(20, MatrixX3fR(1.3f * rest));
  EXPECT_NEAR(gp::strainErrorPct(std::vector<MatrixX3fR>(20, truth[0]), truth, 1, 0, mesh), 0.0, 1e-9);
  EXPECT_NEAR(gp::strainErrorPct(pred, truth, 1, 0, mesh), 10.0, 1e-4);
  for (int t = 0; t < 10; ++t) pred[t] = rest;  // the pre-roll's frames (every 5th is read) are not scored
  EXPECT_NEAR(gp::strainErrorPct(pred, truth, 1, 10, mesh), 10.0, 1e-4);
}

TEST(GarmentErrors, PenetrationCountsTheVerticesInsideTheBodyAndTheirDepth) {
  // The mannequin in its rest pose; half the vertices at its pelvis (inside the hips), half 2 m away. Fails if the
  // share is not of vertices, the depth sign is wrong, or frames before skip are read.
  gp::SmplBody body(gp_test::mannequin());
  const int T = 20, n = 100;
  const Eigen::Vector3d pelvis = body.restJoints().row(0).transpose();
  MatrixX3fR X(n, 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p = i < n / 2 ? pelvis : pelvis + Eigen::Vector3d(2.0, 0.0, 0.0);
    X.row(i) = p.transpose().cast<float>();
  }
  std::vector<MatrixX3fR> pred(T, X);
  for (int t = 0; t < 5; ++t) pred[t].setZero();  // not scored
  const std::vector<gp::SmplPose> poses(T + 1);
  gp::GarmentErrors e;
  gp::addPenetration(pred, poses, 1, 5, body, e);
  EXPECT_NEAR(e.inside_pct, 50.0, 1e-9);
  EXPECT_GT(e.inside_depth_mm, 20.0) << "the pelvis is deep inside the hips";
  gp::GarmentErrors none;
  gp::addPenetration(std::vector<MatrixX3fR>(T, MatrixX3fR::Constant(n, 3, 5.0f)), poses, 1, 0, body, none);
  EXPECT_EQ(none.inside_pct, 0.0);
  EXPECT_EQ(none.inside_depth_mm, 0.0);
}

namespace {

/// A training sequence of `poses` on a body of `betas` whose frame t has the residual (t, body, 0) mm everywhere
/// (its physics made from it).
gp::GcnSequence labelledWalk(const std::vector<gp::SmplPose>& poses, const gp::Betas& betas, int body_label,
                             const gp::TriangleMesh& mesh) {
  gp::GcnSequence s;
  s.poses = poses;
  s.body = std::make_shared<const gp::BodyFrameMaker>(gp_test::mannequin(), mesh, betas);
  s.first_motion_frame = 2;
  gp::BodyFrame frame;
  for (size_t t = 0; t < poses.size(); ++t) {
    s.poses[t].betas = betas;
    s.bodyFrame(static_cast<int>(t), frame);
    MatrixX3fR r = MatrixX3fR::Zero(mesh.V.rows(), 3);
    r.col(0).setConstant(1e-3f * t);
    r.col(1).setConstant(1e-3f * body_label);
    s.physics.emplace_back();
    gp::positionsFromResidual(frame, r, s.physics.back());
  }
  return s;
}

}  // namespace

TEST(NearestFrameOracle, GivesTheResidualOfTheSamePoseOnTheSameBodyWhereverTheBodyStands) {
  // Fails if the joints keep the root's placement or heading (the turned query finds another frame), if the body is
  // not chosen by its betas first (body 0's frames are nearer by joints to a body-1 query of body 0's poses), or if
  // the pre-roll's frames are kept (frame 0 and 1 of the walk are never given).
  const gp::TriangleMesh mesh = chestSheet(6);
  const std::vector<gp::SmplPose> walk = walkPoses(40, 1.0), slow = walkPoses(40, 0.6);
  gp::Betas broad = gp::Betas::Zero();
  broad[1] = 2.0;
  gp::NearestFrameOracle oracle;
  MatrixX3fR unused;
  EXPECT_THROW(oracle.predict(gp::BodyFrame(), unused), gp::InputError);
  oracle.add(labelledWalk(walk, gp::Betas::Zero(), 0, mesh));
  oracle.add(labelledWalk(slow, broad, 1, mesh));
  EXPECT_EQ(oracle.numFrames(), 2 * 38);
  auto residualOf = [&](const gp::SmplPose& p, const gp::Betas& betas) {
    gp::SmplBody body(gp_test::mannequin());
    body.setShape(betas);
    gp::GarmentSkinner skinner(body, mesh);
    gp::SmplPose q = p;
    q.betas = betas;
    gp::BodyFrame frame;
    gp::makeBodyFrame(skinner, q, frame);
    MatrixX3fR X, r;
    oracle.predict(frame, X);
    gp::residualFromPositions(frame, X, r);
    return Eigen::Vector2f(r.col(0).mean() * 1e3f, r.col(1).mean() * 1e3f);  // (frame, body)
  };
  for (const int t : {8, 17, 30}) {  // the stride is 33 frames: no other kept frame has the same pose
    gp::SmplPose moved = walk[t];
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(1.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::AngleAxisd root(turn * gp::axisAngleToMatrix(walk[t].jointAxisAngle(0)));
    moved.pose_rad.head<3>() = root.angle() * root.axis();
    moved.trans_m += Eigen::Vector3d(2.0, 0.0, -1.5);
    const Eigen::Vector2f got = residualOf(moved, gp::Betas::Zero());
    EXPECT_NEAR(got[0], t, 1e-3) << "frame " << t;
    EXPECT_NEAR(got[1], 0.0, 1e-3);
    EXPECT_NEAR(residualOf(walk[t], broad)[1], 1.0, 1e-3) << "the broad body was given the other body's frame";
  }
  EXPECT_GE(residualOf(walk[0], gp::Betas::Zero())[0], 2.0 - 1e-3) << "a pre-roll frame was kept";
}
