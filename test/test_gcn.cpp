// The GCN: the graph and its prioritized subgraphs, the features' invariance, the fused pass against LibTorch, the
// aggregation's transpose, training that lowers its loss, model files, and the predictor a node runs.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <queue>
#include <random>
#include <set>
#include <stdexcept>

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include "garment_prediction/bench/mlp_baseline.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/core/learn/gcn/gcn_trainer.h"
#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/motion/procedural_motion.h"
#include "gcn_fixtures.h"
#include "test_util.h"

namespace {

using gp::MatrixX3fR;
using gp::MatrixXfR;


/// Hop orders from `root` by a plain breadth-first search over the whole graph (no early stop), with the
/// sampler's rule that joints do not lead back into the garment.
std::vector<int> hopOrders(const gp::GarmentGraph& g, int root) {
  std::vector<int> hop(g.numNodes(), -1);
  std::queue<int> q;
  hop[root] = 0;
  q.push(root);
  while (!q.empty()) {
    const int u = q.front();
    q.pop();
    std::vector<int> next;
    if (u < g.num_vertices) {
      next = g.mesh_edges[u];
      for (int j : g.vertex_joints[u]) next.push_back(g.num_vertices + j);
    } else {
      for (int j : g.skeleton_edges[u - g.num_vertices]) next.push_back(g.num_vertices + j);
    }
    for (int v : next) {
      if (hop[v] < 0) {
        hop[v] = hop[u] + 1;
        q.push(v);
      }
    }
  }
  return hop;
}

TEST(SubgraphSampler, KeepsTheHighestPrioritiesJointsFirstWithinAnOrder) {
  const gp::TriangleMesh mesh = chestSheet(12);
  const gp::GarmentGraph g = graphOf(mesh);
  gp::SamplerConfig config;
  config.size_p = 40;
  config.alpha = 0.9;
  config.beta = 0.8;
  const gp::SubgraphTable t = gp::sampleSubgraphs(g, config);
  ASSERT_EQ(t.rows, g.num_vertices);
  ASSERT_EQ(t.width, 40);
  gp::validateSubgraphTable(t, g.numNodes(), "table");
  for (int root : {0, 5, 77, 143}) {
    const std::vector<int> hop = hopOrders(g, root);
    // The p best of every reachable node by eq. 13, computed without the sampler's early stop.
    std::vector<double> priority(g.numNodes(), -1.0);
    for (int v = 0; v < g.numNodes(); ++v) {
      if (hop[v] >= 0) priority[v] = std::pow(config.beta, hop[v]) * (v < g.num_vertices ? config.alpha : 1.0);
    }
    std::vector<double> sorted = priority;
    std::sort(sorted.rbegin(), sorted.rend());
    const double pth = sorted[config.size_p - 1];
    std::set<int> row;
    bool joint_seen = false;
    for (int k = 0; k < t.width; ++k) {
      const int v = t.node[root * t.width + k];
      row.insert(v);
      EXPECT_EQ(t.hop[root * t.width + k], hop[v]) << "root " << root << " slot " << k;
      EXPECT_GE(priority[v], pth - 1e-12) << "root " << root << ": node " << v << " is not among the p best";
      if (k > 0) {
        const int u = t.node[root * t.width + k - 1];
        EXPECT_GE(priority[u], priority[v] - 1e-12) << "root " << root << ": priorities not ordered at slot " << k;
        // Within one hop order, joints come before garment vertices.
        if (hop[u] == hop[v]) {
          EXPECT_FALSE(u < g.num_vertices && v >= g.num_vertices) << "root " << root;
        }
      }
      joint_seen = joint_seen || v >= g.num_vertices;
      // Weights follow the priorities.
      EXPECT_NEAR(t.weight[root * t.width + k] / t.weight[root * t.width], priority[v] / priority[root], 1e-5);
    }
    EXPECT_EQ(row.size(), static_cast<size_t>(t.width)) << "a node appears twice";
    EXPECT_EQ(t.node[root * t.width], root) << "the vertex itself heads its subgraph";
    EXPECT_TRUE(joint_seen);
    for (int j : g.vertex_joints[root]) EXPECT_TRUE(row.count(g.num_vertices + j)) << "nearest joint " << j << " missing";
  }
  EXPECT_EQ(gp::sampleSubgraphs(g, config).node, t.node) << "sampling is not deterministic";
}

TEST(SubgraphSampler, PadsSmallNeighbourhoodsAndRejectsBadConfigs) {
  const gp::TriangleMesh mesh = chestSheet(3);
  const gp::GarmentGraph g = graphOf(mesh);
  gp::SamplerConfig config;
  config.size_p = 100;  // 9 vertices + 24 joints cannot fill it
  const gp::SubgraphTable t = gp::sampleSubgraphs(g, config);
  gp::validateSubgraphTable(t, g.numNodes(), "table");
  int padded = 0;
  for (int k = 0; k < t.width; ++k) padded += t.hop[k] == 255 ? 1 : 0;
  EXPECT_EQ(padded, 100 - 33);
  config.alpha = 0.0;
  EXPECT_THROW(gp::sampleSubgraphs(g, config), gp::InputError);
}

/// The same motion turned by `yaw` about the vertical and moved by `shift`.
gp::SmplPose turned(const gp::SmplPose& p, double yaw, const Eigen::Vector3d& shift, const Eigen::Vector3d& pelvis_rest) {
  gp::SmplPose q = p;
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d aa = p.jointAxisAngle(0);
  const Eigen::Matrix3d R = aa.norm() > 0 ? Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix()
                                          : Eigen::Matrix3d::Identity();
  const Eigen::AngleAxisd turned_root(Ry * R);
  q.pose_rad.head<3>() = turned_root.angle() * turned_root.axis();
  q.trans_m = Ry * (pelvis_rest + p.trans_m) + shift - pelvis_rest;
  return q;
}

TEST(GcnFeatures, RootTranslationAndHeadingChangeNothing) {
  gp::SmplBody body(gp_test::mannequin());
  gp::GarmentSkinner skinner(body, gp_test::garment("trousers"));
  const std::vector<gp::SmplPose> poses = walkPoses(24, 1.0);
  const Eigen::Vector3d pelvis = body.restJoints().row(0).transpose();
  const int n = skinner.numVertices();
  const MatrixX3fR rest_rel = gp::restRelativeToPelvis(body.model(), skinner.restMesh());
  MatrixX3fR r_cur = MatrixX3fR::Random(n, 3) * 0.01f, r_prev = MatrixX3fR::Random(n, 3) * 0.01f;
  MatrixXfR Xa(n, gp::kGcnGarmentFeatures), Xb(n, gp::kGcnGarmentFeatures);
  MatrixXfR Ja(gp::kNumJoints, gp::kGcnJointFeatures), Jb(gp::kNumJoints, gp::kGcnJointFeatures);
  gp::BodyFrame a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    gp::makeBodyFrame(skinner, poses[20 + k], a[k]);
    gp::makeBodyFrame(skinner, turned(poses[20 + k], 2.1, Eigen::Vector3d(3.0, 0.2, -5.0), pelvis), b[k]);
  }
  // The world placements differ by metres...
  ASSERT_GT((a[2].skinned_m - b[2].skinned_m).rowwise().norm().minCoeff(), 0.5f);
  gp::garmentFeatures(a[0], a[1], a[2], r_cur, r_prev, rest_rel, 30.0, Xa.data(), 0, n);
  gp::garmentFeatures(b[0], b[1], b[2], r_cur, r_prev, rest_rel, 30.0, Xb.data(), 0, n);
  gp::jointFeatures(a[0], a[1], a[2], 30.0, Ja.data());
  gp::jointFeatures(b[0], b[1], b[2], 30.0, Jb.data());
  // ...the features do not (velocities of ~1 m/s to float precision).
  EXPECT_LT((Xa - Xb).cwiseAbs().maxCoeff(), 2e-3f);
  EXPECT_LT((Ja - Jb).cwiseAbs().maxCoeff(), 2e-3f);
  EXPECT_GT(Xa.middleCols(6, 3).rowwise().norm().maxCoeff(), 0.3f) << "the walk moves the garment";
  // And a residual maps to the same cloth relative to the body in both placements.
  MatrixX3fR Xwa, Xwb;
  gp::positionsFromResidual(a[2], r_cur, Xwa);
  gp::positionsFromResidual(b[2], r_cur, Xwb);
  MatrixX3fR back;
  gp::residualFromPositions(b[2], Xwb, back);
  EXPECT_LT((back - r_cur).cwiseAbs().maxCoeff(), 1e-5f);
  EXPECT_NEAR((Xwa - a[2].skinned_m).rowwise().norm().sum(), (Xwb - b[2].skinned_m).rowwise().norm().sum(), 1e-2);
  // The recent motion too: each joint's displacement over 1, 4 and 16 frames, in the pelvis frame (taken in the
  // world's, it turns and fails here).
  std::vector<gp::BodyFrame> seq_a(poses.size()), seq_b(poses.size());
  for (size_t t = 0; t < poses.size(); ++t) {
    gp::makeBodyFrame(skinner, poses[t], seq_a[t]);
    gp::makeBodyFrame(skinner, turned(poses[t], 2.1, Eigen::Vector3d(3.0, 0.2, -5.0), pelvis), seq_b[t]);
  }
  const std::vector<int> lags = {1, 4, 16};
  Eigen::VectorXf Ha(3 * gp::kGcnHistoryPerLag), Hb(3 * gp::kGcnHistoryPerLag), H_first(3 * gp::kGcnHistoryPerLag);
  gp::historyFeatures(seq_a, 22, lags, Ha.data());
  gp::historyFeatures(seq_b, 22, lags, Hb.data());
  EXPECT_LT((Ha - Hb).cwiseAbs().maxCoeff(), 1e-4f);
  // The pelvis's displacement over one frame is its velocity over it, in its own frame at t+1 (the same numbers
  // jointFeatures gives as m/s).
  EXPECT_LT((Ha.head<3>() * 30.0f - Ja.row(0).segment<3>(3).transpose()).cwiseAbs().maxCoeff(), 1e-3f)
      << "lag 1 is the velocity into t+1 (the joint features' frames 21 -> 22)";
  EXPECT_GT((Ha.segment<gp::kGcnHistoryPerLag>(2 * gp::kGcnHistoryPerLag) -
             Ha.segment<gp::kGcnHistoryPerLag>(gp::kGcnHistoryPerLag)).cwiseAbs().maxCoeff(), 0.01f)
      << "each lag reads its own frame: over 4 and 16 frames of the walk some joint moves centimetres apart";
  // Before the first frame the sequence is clamped to it: lag 16 at frame 4 is the displacement from frame 0.
  gp::historyFeatures(seq_a, 4, lags, H_first.data());
  Eigen::VectorXf from_zero(3 * gp::kGcnHistoryPerLag);
  const gp::JointsF* past[3] = {&seq_a[3].joints_m, &seq_a[0].joints_m, &seq_a[0].joints_m};
  gp::historyFeatures(seq_a[4], past, 3, from_zero.data());
  EXPECT_EQ(H_first, from_zero);
}

void expectSameOutput(const gp::GcnModel& m, const gp::GcnModel& back) {
  const int n = static_cast<int>(m.garment_rest.V.rows());
  const MatrixXfR Xg = MatrixXfR::Random(n, gp::kGcnGarmentFeatures);
  const MatrixXfR Xj = MatrixXfR::Random(gp::kNumJoints, gp::kGcnJointFeatures);
  const Eigen::VectorXf Xs = Eigen::VectorXf::Random(gp::kGcnShapeFeatures);
  const Eigen::VectorXf Xh = Eigen::VectorXf::Random(gp::gcnHistoryInputs(m.config));
  gp::GcnWorkspace wa(m), wb(back);
  MatrixX3fR a(n, 3), b(n, 3);
  gp::gcnForward(m, Xg.data(), Xj.data(), Xs.data(), Xh.data(), wa, a.data(), 1);
  gp::gcnForward(back, Xg.data(), Xj.data(), Xs.data(), Xh.data(), wb, b.data(), 1);
  EXPECT_EQ(a, b);
}

TEST(GcnModel, FusedPassMatchesLibTorch) {
  const gp::TriangleMesh mesh = chestSheet(20);
  const gp::GcnModel m = randomModel(mesh, 60, 3);
  const int n = static_cast<int>(mesh.V.rows());
  const MatrixXfR Xg = MatrixXfR::Random(n, gp::kGcnGarmentFeatures);
  const MatrixXfR Xj = MatrixXfR::Random(gp::kNumJoints, gp::kGcnJointFeatures);
  const MatrixXfR Xs = MatrixXfR::Random(1, gp::kGcnShapeFeatures);
  const MatrixX3fR torch_out = gp::gcnForwardTorch(m, Xg, Xj, Xs);
  for (int threads : {1, 2}) {
    gp::GcnWorkspace ws(m);
    MatrixX3fR fused(n, 3);
    gp::gcnForward(m, Xg.data(), Xj.data(), Xs.data(), nullptr, ws, fused.data(), threads);
    const float scale = torch_out.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 1e-3f);
    EXPECT_LT((fused - torch_out).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.0f, scale / 0.01f)) << threads << " threads";
  }
  // Ignoring the aggregation (zeroing its weights) changes the output: the test sees the subgraphs.
  gp::GcnModel no_agg = m;
  no_agg.decoder[0].W.middleCols(gp::kGcnGarmentFeatures + m.config.latent, m.config.latent).setZero();
  gp::GcnWorkspace ws(no_agg);
  MatrixX3fR fused(n, 3);
  gp::gcnForward(no_agg, Xg.data(), Xj.data(), Xs.data(), nullptr, ws, fused.data(), 1);
  EXPECT_GT((fused - torch_out).cwiseAbs().maxCoeff(), 1e-4f);
  // Another body shape changes the output in both paths alike: the betas reach the pose code.
  const MatrixXfR Xs2 = Xs.array() + 3.0f;
  const MatrixX3fR torch_out2 = gp::gcnForwardTorch(m, Xg, Xj, Xs2);
  gp::GcnWorkspace ws2(m);
  gp::gcnForward(m, Xg.data(), Xj.data(), Xs2.data(), nullptr, ws2, fused.data(), 1);
  EXPECT_GT((torch_out2 - torch_out).cwiseAbs().maxCoeff(), 1e-2f * torch_out.cwiseAbs().maxCoeff());
  EXPECT_LT((fused - torch_out2).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.0f, torch_out2.cwiseAbs().maxCoeff() / 0.01f));
  // And so do other vertex embeddings.
  gp::GcnModel other = m;
  other.vertex_embedding.array() += 0.5f;
  const MatrixX3fR torch_out3 = gp::gcnForwardTorch(other, Xg, Xj, Xs);
  gp::GcnWorkspace ws3(other);
  gp::gcnForward(other, Xg.data(), Xj.data(), Xs.data(), nullptr, ws3, fused.data(), 1);
  EXPECT_GT((torch_out3 - torch_out).cwiseAbs().maxCoeff(), 1e-2f * torch_out.cwiseAbs().maxCoeff());
  EXPECT_LT((fused - torch_out3).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.0f, torch_out3.cwiseAbs().maxCoeff() / 0.01f));
  // Features of scale 0 (a model without state, a beta never varied) are skipped by the fused pass: the columns it
  // reads must still be the right ones (here the state's six and one joint feature in the middle of the rows).
  gp::GcnModel stateless = m;
  stateless.garment_scale.head(6).setZero();
  stateless.joint_scale[4] = 0.0f;
  const MatrixX3fR torch_out4 = gp::gcnForwardTorch(stateless, Xg, Xj, Xs);
  gp::GcnWorkspace ws4(stateless);
  EXPECT_EQ(ws4.garment_columns.size(), static_cast<size_t>(gp::kGcnGarmentFeatures - 6));
  gp::gcnForward(stateless, Xg.data(), Xj.data(), Xs.data(), nullptr, ws4, fused.data(), 2);
  EXPECT_GT((torch_out4 - torch_out).cwiseAbs().maxCoeff(), 1e-2f * torch_out.cwiseAbs().maxCoeff());
  EXPECT_LT((fused - torch_out4).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.0f, torch_out4.cwiseAbs().maxCoeff() / 0.01f));
  // The recent-motion features reach the pose code in both paths alike, normalized by the model's own statistics
  // (a fused pass that left them out, or read them raw, differs from LibTorch here).
  const gp::GcnModel with_history = randomModel(mesh, 60, 3, {2, 8});
  const MatrixXfR Xh = MatrixXfR::Random(1, gp::gcnHistoryInputs(with_history.config)) * 0.3f;
  const MatrixX3fR torch_h = gp::gcnForwardTorch(with_history, Xg, Xj, Xs, Xh);
  const MatrixX3fR torch_h2 = gp::gcnForwardTorch(with_history, Xg, Xj, Xs, MatrixXfR(Xh.array() + 0.2f));
  EXPECT_GT((torch_h2 - torch_h).cwiseAbs().maxCoeff(), 1e-2f * torch_h.cwiseAbs().maxCoeff());
  gp::GcnWorkspace ws5(with_history);
  gp::gcnForward(with_history, Xg.data(), Xj.data(), Xs.data(), Xh.data(), ws5, fused.data(), 2);
  EXPECT_LT((fused - torch_h).cwiseAbs().maxCoeff(), 1e-5f * std::max(1.0f, torch_h.cwiseAbs().maxCoeff() / 0.01f));
}

TEST(SubgraphAggregation, BackwardIsTheTransposeOfForward) {
  // <A x, y> = <x, A^T y> for random codes x and output gradients y.
  const int rows = 50, nodes = 70, p = 9, C = 16;
  std::mt19937 rng(5);
  std::vector<int32_t> node(rows * p);
  std::vector<float> weight(rows * p);
  for (int i = 0; i < rows * p; ++i) {
    node[i] = std::uniform_int_distribution<int>(0, nodes - 1)(rng);
    weight[i] = std::uniform_real_distribution<float>(0.0f, 1.0f)(rng);
  }
  const MatrixXfR x = MatrixXfR::Random(nodes, C), y = MatrixXfR::Random(rows, C);
  MatrixXfR Ax(rows, C), ATy = MatrixXfR::Zero(nodes, C);
  gp::aggregateSubgraphs(x.data(), C, node.data(), weight.data(), p, 0, rows, Ax.data());
  gp::aggregateSubgraphsTransposed(y.data(), C, node.data(), weight.data(), p, rows, 0, 7, ATy.data());
  gp::aggregateSubgraphsTransposed(y.data(), C, node.data(), weight.data(), p, rows, 7, C, ATy.data());
  EXPECT_NEAR((Ax.array() * y.array()).sum(), (x.array() * ATy.array()).sum(), 1e-3);
  // Row 3 by hand.
  Eigen::RowVectorXf r3 = Eigen::RowVectorXf::Zero(C);
  for (int k = 0; k < p; ++k) r3 += weight[3 * p + k] * x.row(node[3 * p + k]);
  EXPECT_LT((Ax.row(3) - r3).cwiseAbs().maxCoeff(), 1e-5f);
}

/// A dataset with a known law: the cloth lags the body, r(t) = 0.8 r(t-1) - R^T (S(t) - S(t-1)).
gp::GcnDataset syntheticDataset(const gp::TriangleMesh& mesh) {
  gp::GcnDataset d;
  d.garment = mesh;
  d.multiprecision = false;  // its own mesh: validated against its own physics
  d.garment_name = "sheet";
  d.body_model = gp_test::mannequin();
  d.fps = 30.0;
  gp::SmplBody body(d.body_model);
  gp::GarmentSkinner skinner(body, mesh);
  d.rest_relative = gp::restRelativeToPelvis(body.model(), mesh);
  for (int s = 0; s < 2; ++s) {
    gp::GcnSequence seq;
    seq.spec.name = s == 0 ? "train" : "validation";
    seq.spec.validation = s == 1;
    seq.poses = walkPoses(40, s == 0 ? 1.0 : 0.8);
    seq.body = std::make_shared<const gp::BodyFrameMaker>(d.body_model, mesh, gp::Betas::Zero());
    std::vector<gp::BodyFrame> frames(seq.poses.size());
    MatrixX3fR r = MatrixX3fR::Zero(mesh.V.rows(), 3);
    for (size_t t = 0; t < seq.poses.size(); ++t) {
      gp::makeBodyFrame(skinner, seq.poses[t], frames[t]);
      for (int i = 0; t > 0 && i < r.rows(); ++i) {
        const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> R(frames[t].rotation.row(i).data());
        r.row(i) = 0.8f * r.row(i) -
                   1.0f * (R.transpose() * (frames[t].skinned_m.row(i) - frames[t - 1].skinned_m.row(i)).transpose()).transpose();
      }
      MatrixX3fR X;
      gp::positionsFromResidual(frames[t], r, X);
      seq.physics.push_back(X);
    }
    d.sequences.push_back(std::move(seq));
  }
  return d;
}

TEST(GcnTrainer, ShapeNormalizationDropsBetasTheTrainingBodiesNeverVaried) {
  const gp::TriangleMesh mesh = chestSheet(8);
  gp::GcnDataset data = syntheticDataset(mesh);
  // Two training bodies that differ in beta 0 only.
  gp::GcnDataset two = data;
  two.sequences.insert(two.sequences.begin(), data.sequences[0]);
  for (int s = 0; s < 2; ++s) {
    gp::Betas betas = gp::Betas::Zero();
    betas[0] = s == 0 ? 1.0 : -1.0;
    two.sequences[s].body = std::make_shared<const gp::BodyFrameMaker>(data.body_model, mesh, betas);
  }
  gp::GcnModel m = randomModel(mesh, 16, 4);
  gp::fitNormalization(two, m);
  EXPECT_NEAR(m.shape_mean[0], 0.0f, 1e-6f);
  EXPECT_NEAR(m.shape_scale[0], 1.0f, 1e-4f);
  for (int k = 1; k < gp::kGcnShapeFeatures; ++k) EXPECT_EQ(m.shape_scale[k], 0.0f) << "beta " << k;
  const int n = static_cast<int>(mesh.V.rows());
  const MatrixXfR Xg = MatrixXfR::Random(n, gp::kGcnGarmentFeatures);
  const MatrixXfR Xj = MatrixXfR::Random(gp::kNumJoints, gp::kGcnJointFeatures);
  Eigen::Matrix<float, gp::kGcnShapeFeatures, 1> betas = Eigen::Matrix<float, gp::kGcnShapeFeatures, 1>::Zero();
  gp::GcnWorkspace ws(m);
  MatrixX3fR a(n, 3), b(n, 3);
  gp::gcnForward(m, Xg.data(), Xj.data(), betas.data(), nullptr, ws, a.data(), 1);
  betas[3] = 2.0f;  // a beta no training body had: no untrained weight sees it
  gp::gcnForward(m, Xg.data(), Xj.data(), betas.data(), nullptr, ws, b.data(), 1);
  EXPECT_EQ(a, b);
  betas[0] = 3.0f;  // the one they had does matter
  gp::gcnForward(m, Xg.data(), Xj.data(), betas.data(), nullptr, ws, b.data(), 1);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-3f * a.cwiseAbs().maxCoeff());
}

TEST(GcnTrainer, TheHeldOutBlockIsNeverTrainedOn) {
  // The paper's protocol: the last fifth of each training sequence is held out. Its physics is made NaN here, so
  // one held-out target or feature drawn into training or into the normalization makes the loss NaN (a pool that
  // ends one frame late does).
  const gp::TriangleMesh mesh = chestSheet(6);
  gp::GcnDataset data = syntheticDataset(mesh);
  gp::GcnSequence& train = data.sequences[0];
  const int held = train.heldOutFrom(0.2);
  EXPECT_EQ(held, 1 + static_cast<int>(0.8 * 39));
  EXPECT_EQ(train.heldOutFrom(0.0), train.frames());
  for (int t = held; t < train.frames(); ++t) {
    train.physics[t].setConstant(std::nanf(""));  // and so its residuals
  }
  gp::GcnTrainConfig c;
  c.model.encoder_hidden = 8;
  c.model.latent = 8;
  c.model.decoder_hidden = 8;
  c.model.sampler.size_p = 16;
  c.model.pose_code = 0;
  c.model.shape_input = false;
  c.epochs = 2;
  c.iterations_per_epoch = 40;
  c.frames_per_batch = 4;
  c.vertices_per_frame = 36;
  c.threads = 1;
  c.model.state_input = true;  // and the unrolled stage, whose windows must end before the block too
  c.model.delta_output = true;
  c.rollout_epochs = 1;
  c.rollout_iterations_per_epoch = 20;
  c.rollout_ramp = 2;
  c.held_out_share = 0.2;
  std::vector<gp::GcnEpochReport> reports;
  gp::trainGcn(data, c, [&](const gp::GcnEpochReport& r) { reports.push_back(r); });
  for (const auto& r : reports) EXPECT_TRUE(std::isfinite(r.train_loss)) << "epoch " << r.epoch;
  c.held_out_share = 0.0;
  reports.clear();
  gp::trainGcn(data, c, [&](const gp::GcnEpochReport& r) { reports.push_back(r); });
  EXPECT_FALSE(std::isfinite(reports.back().train_loss)) << "the NaN frames are not reached: the test shows nothing";
}

namespace {

/// A tiny stateful model of the synthetic law: its training setting (ATinyModelLowersItsLossAndItsRolloutError).
gp::GcnTrainConfig tinyStatefulConfig() {
  gp::GcnTrainConfig c;
  c.model.encoder_hidden = 16;
  c.model.latent = 8;
  c.model.decoder_hidden = 16;
  c.model.sampler.size_p = 16;
  c.model.pose_code = 0;  // the law is local; a pose code would only memorize the one training motion
  c.model.shape_input = false;  // one body
  c.model.delta_output = true;  // the law has memory: the model must see and integrate its state
  c.model.state_input = true;
  c.epochs = 8;
  c.iterations_per_epoch = 60;
  c.frames_per_batch = 4;
  c.vertices_per_frame = 64;
  c.learning_rate = 3e-3;
  c.state_noise_m = 1e-4;
  c.threads = 1;
  return c;
}

/// Skinning's mean vertex error against a sequence's physics from frame 1 [m] (r = 0: the scale a model must beat).
double skinningErrorM(const gp::GcnSequence& v) {
  double sum = 0.0;
  gp::BodyFrame frame;
  for (int t = 1; t < v.frames(); ++t) {
    v.bodyFrame(t, frame);
    sum += (v.physics[t] - frame.skinned_m).rowwise().norm().mean();
  }
  return sum / (v.frames() - 1);
}

}  // namespace

TEST(GcnTrainer, TheCharbonnierLossIsADistanceInMetresAndTrains) {
  // The loss gp eval's metric matches: per vertex about |error| in metres. Fails if the error is left in the
  // normalized units (a loss near 1, not near the millimetres skinning is off), or if the loss does not train.
  const gp::GcnDataset data = syntheticDataset(chestSheet(8));
  gp::GcnTrainConfig c = tinyStatefulConfig();
  c.loss = gp::GcnLoss::kCharbonnier;
  c.charbonnier_eps_m = 1e-4;
  std::vector<gp::GcnEpochReport> reports;
  gp::trainGcn(data, c, [&](const gp::GcnEpochReport& r) { reports.push_back(r); });
  const double skin_m = skinningErrorM(data.sequences[1]);
  EXPECT_LT(reports.front().train_loss, 2.0 * skin_m) << "the loss is not in metres";
  EXPECT_GT(reports.front().train_loss, 0.02 * skin_m) << "the loss is not a distance (squared metres?)";
  EXPECT_LT(reports.back().train_loss, 0.5 * reports.front().train_loss);
  EXPECT_LT(reports.back().validation_error_mm, 0.4 * 1000.0 * skin_m);
}

namespace {

/// Each vertex's distance to the body it is worn on [m] (the body's collider at the frame's pose; +inf without a
/// part within reach), over frames `first`.. of X (frame k of X is frame first + k of `seq`).
std::vector<double> bodyDistances(const gp::GcnDataset& data, const gp::GcnSequence& seq,
                                  const std::vector<MatrixX3fR>& X, int first) {
  gp::SmplBody body(data.body_model);
  body.setShape(seq.spec.betas);
  const auto collider = gp::makeBodyCollider(body);
  std::vector<double> d;
  for (size_t k = 0; k < X.size(); ++k) {
    const auto skinning = body.skeleton(seq.poses[first + k]).skinning;
    collider->setPose(skinning);
    collider->setPose(skinning);
    const gp::MatrixX3dR x = X[k].cast<double>();
    collider->selectCandidates(x, 0.05);
    for (int i = 0; i < x.rows(); ++i) {
      gp::BodyContact c;
      d.push_back(collider->query(i, x.row(i).transpose(), c) ? c.distance_m : INFINITY);
    }
  }
  return d;
}

}  // namespace

TEST(GcnTrainer, ThePenetrationTermKeepsWhatItPredictsOutOfTheBody) {
  // A truth 1 cm inside the chest under a sheet, the body walking turned a quarter about the vertical (so the
  // vertices' frames are not the world's): fitted alone, the model puts most of the sheet inside; with the
  // penetration term, little of it. A term of the wrong sign pushes it in; its normal left in the world frame pushes
  // it sideways.
  const gp::SmplBody rest(gp_test::mannequin());
  double front_z = -INFINITY;  // the sheet 2 cm in front of the chest
  for (int i = 0; i < rest.restVertices().rows(); ++i) {
    const Eigen::Vector3d v = rest.restVertices().row(i).transpose();
    if (std::abs(v.x()) < 0.1 && v.y() > 0.1 && v.y() < 0.3) front_z = std::max(front_z, v.z());
  }
  const gp::TriangleMesh mesh = gp::makeGrid(8, 8, 0.2, 0.2, Eigen::Vector3d(-0.1, 0.1, front_z + 0.02),
                                             Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  gp::GcnDataset data = syntheticDataset(mesh);
  int near = 0, all = 0;
  for (gp::GcnSequence& seq : data.sequences) {
    gp::SmplBody body(data.body_model);
    const auto collider = gp::makeBodyCollider(body);
    gp::BodyFrame frame;
    for (int t = 0; t < seq.frames(); ++t) {
      const Eigen::Matrix3d turn = gp::axisAngleToMatrix(Eigen::Vector3d(0.0, 0.5 * M_PI, 0.0));
      seq.poses[t].pose_rad.head<3>() = gp::matrixToAxisAngle(turn * gp::axisAngleToMatrix(seq.poses[t].jointAxisAngle(0)));
      seq.bodyFrame(t, frame);
      const auto skinning = body.skeleton(seq.poses[t]).skinning;
      collider->setPose(skinning);
      collider->setPose(skinning);
      const gp::MatrixX3dR S = frame.skinned_m.cast<double>();
      seq.physics[t] = frame.skinned_m;
      collider->selectCandidates(S, 0.05);
      for (int i = 0; i < S.rows(); ++i) {
        gp::BodyContact c;
        ++all;
        if (!collider->query(i, S.row(i).transpose(), c) || c.pinched) continue;
        ++near;
        seq.physics[t].row(i) = (S.row(i) - (c.distance_m + 0.01) * c.normal.transpose()).cast<float>();
      }
    }
  }
  ASSERT_GT(near, 0.7 * all) << "the sheet is out of the body's reach: the test shows nothing";
  gp::GcnTrainConfig c = tinyStatefulConfig();
  c.model.delta_output = false;
  c.model.state_input = false;
  c.loss = gp::GcnLoss::kCharbonnier;
  auto insideShare = [&](const gp::GcnModel& m) {
    const gp::GcnSequence& v = data.sequences[1];
    std::vector<MatrixX3fR> X;
    gp::rolloutGcn(m, data, v, 0, X);
    X.erase(X.begin(), X.begin() + 1);
    const std::vector<double> d = bodyDistances(data, v, X, 1);
    return std::count_if(d.begin(), d.end(), [](double x) { return x < 0.0; }) / static_cast<double>(d.size());
  };
  const double fitted = insideShare(gp::trainGcn(data, c));
  c.penetration_weight = 3.0;
  c.penetration_clearance_m = 0.002;
  const double kept_out = insideShare(gp::trainGcn(data, c));
  EXPECT_GT(fitted, 0.5) << "the model did not learn the truth inside the body";
  EXPECT_LT(kept_out, 0.3 * fitted);
}

TEST(GcnTrainer, ATinyModelLowersItsLossAndItsRolloutError) {
  const gp::TriangleMesh mesh = chestSheet(8);
  const gp::GcnDataset data = syntheticDataset(mesh);
  gp::GcnTrainConfig c = tinyStatefulConfig();
  c.model.vertex_embedding = 2;
  c.rollout_epochs = 1;  // and the unrolled stage runs
  c.rollout_iterations_per_epoch = 10;
  c.rollout_ramp = 3;
  std::vector<gp::GcnEpochReport> reports;
  const gp::GcnModel m = gp::trainGcn(data, c, [&](const gp::GcnEpochReport& r) { reports.push_back(r); });
  ASSERT_EQ(reports.size(), 9u);
  EXPECT_EQ(reports.back().stage, "rollout");
  EXPECT_LT(reports[7].train_loss, 0.2 * reports[0].train_loss);
  for (const auto& r : reports) EXPECT_TRUE(std::isfinite(r.validation_error_mm));
  // Skinning alone (r = 0) against the same validation physics, for scale: the model must beat it.
  EXPECT_LT(reports.back().validation_error_mm, 0.25 * 1000.0 * skinningErrorM(data.sequences[1]));
  // Two runs with the same seed train the same model.
  const gp::GcnModel again = gp::trainGcn(data, c);
  EXPECT_EQ(again.decoder.back().W, m.decoder.back().W);
  EXPECT_EQ(again.vertex_embedding, m.vertex_embedding);
  // The embeddings were trained (and copied back), not left at their initial values.
  const gp::GcnModel init = gp::initGcnModel(c.model, mesh, gp::sampleSubgraphs(graphOf(mesh), c.model.sampler), c.seed);
  ASSERT_EQ(init.vertex_embedding.rows(), m.vertex_embedding.rows());
  EXPECT_GT((m.vertex_embedding - init.vertex_embedding).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(GcnTrainer, TheWeightAverageIsTheModelReturnedAndValidated) {
  const gp::TriangleMesh mesh = chestSheet(8);
  const gp::GcnDataset data = syntheticDataset(mesh);
  gp::GcnTrainConfig c;
  c.model.encoder_hidden = 8;
  c.model.latent = 8;
  c.model.decoder_hidden = 8;
  c.model.sampler.size_p = 16;
  c.model.shape_input = false;
  c.model.pose_code = 0;
  c.epochs = 3;
  c.iterations_per_epoch = 30;
  c.frames_per_batch = 2;
  c.vertices_per_frame = 32;
  c.threads = 1;
  c.weight_average = 0.0;
  const gp::GcnModel last = gp::trainGcn(data, c);
  // An average that forgets at once is the last iterate: the average follows the weights.
  c.weight_average = 1e-9;
  const gp::GcnModel nearly_last = gp::trainGcn(data, c);
  EXPECT_LT((nearly_last.decoder[0].W - last.decoder[0].W).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_LT((nearly_last.vertex_embedding - last.vertex_embedding).cwiseAbs().maxCoeff(), 1e-6f);
  // A long average is another model, and the one the last report validated.
  c.weight_average = 0.95;
  std::vector<gp::GcnEpochReport> reports;
  const gp::GcnModel averaged = gp::trainGcn(data, c, [&](const gp::GcnEpochReport& r) { reports.push_back(r); });
  EXPECT_GT((averaged.decoder[0].W - last.decoder[0].W).cwiseAbs().maxCoeff(), 1e-4f);
  // Validated as gp eval runs a model: from the start at frame 0, scored from frame 1.
  std::vector<MatrixX3fR> X;
  gp::rolloutGcn(averaged, data, data.sequences[1], 0, X);
  X.erase(X.begin());
  EXPECT_NEAR(reports.back().validation_error_mm, 1000.0 * gp::meanVertexDistance(X, data.sequences[1].physics, 1), 1e-9);
  gp::rolloutGcn(last, data, data.sequences[1], 0, X);
  X.erase(X.begin());
  EXPECT_GT(std::abs(reports.back().validation_error_mm - 1000.0 * gp::meanVertexDistance(X, data.sequences[1].physics, 1)),
            1e-6);
  // A run stopped after its second epoch and resumed from its checkpoint ends with the same average.
  c.checkpoint_dir = gp_test::tmpPath("gcn_average_ckpt");
  std::filesystem::remove_all(c.checkpoint_dir);
  try {
    gp::trainGcn(data, c, [](const gp::GcnEpochReport& r) {
      if (r.epoch == 2) throw std::runtime_error("stop");
    });
    FAIL() << "the run was not stopped";
  } catch (const std::runtime_error&) {
  }
  c.resume = true;
  const gp::GcnModel resumed = gp::trainGcn(data, c);
  EXPECT_EQ(resumed.decoder[0].W, averaged.decoder[0].W);
  EXPECT_EQ(resumed.vertex_embedding, averaged.vertex_embedding);
}

TEST(MlpBaseline, LearnsAndAResumedRunTrainsWhatTheUninterruptedOneDoes) {
  // Six epochs straight, and the same stopped after its second and resumed from the checkpoint: the same
  // weights to the bit. Fails on a resume that ignores the saved weights or Adam's moments, restarts the epoch count
  // (another learning-rate schedule, more epochs) or draws other minibatches (the shuffles not replayed).
  const gp::TriangleMesh mesh = chestSheet(8);
  const gp::GcnDataset data = syntheticDataset(mesh);
  gp::MlpBaselineConfig c;
  c.hidden = 16;
  c.epochs = 6;
  c.batch = 4;
  c.learning_rate = 1e-2;
  c.threads = 1;
  std::vector<double> losses;
  const gp::MlpBaseline full =
      gp::MlpBaseline::train(data, c, [&](int, double loss, double) { losses.push_back(loss); });
  ASSERT_EQ(losses.size(), 6u);
  EXPECT_LT(losses.back(), 0.5 * losses.front());
  c.checkpoint_dir = gp_test::tmpPath("mlp_ckpt");
  std::filesystem::remove_all(c.checkpoint_dir);
  c.resume = true;
  EXPECT_THROW(gp::MlpBaseline::train(data, c), gp::FileError);  // nothing to resume from
  c.resume = false;
  try {
    gp::MlpBaseline::train(data, c, [](int epoch, double, double) {
      if (epoch == 2) throw std::runtime_error("stop");
    });
    FAIL() << "the run was not stopped";
  } catch (const std::runtime_error&) {
  }
  // What an interrupted write of the next checkpoint leaves (its directory half written) is not resumed from.
  std::filesystem::create_directories(c.checkpoint_dir + "/epoch-3");
  std::ofstream(c.checkpoint_dir + "/epoch-3/model.pt") << "half";
  c.resume = true;
  int first_reported = 0;
  const gp::MlpBaseline resumed = gp::MlpBaseline::train(data, c, [&](int epoch, double, double) {
    if (first_reported == 0) first_reported = epoch;
  });
  EXPECT_EQ(first_reported, 3);
  MatrixX3fR a, b;
  for (const gp::SmplPose& pose : data.sequences[1].poses) {
    full.predict(pose, a);
    resumed.predict(pose, b);
    ASSERT_EQ(a, b);
  }
  c.hidden = 8;  // a checkpoint of another network is refused, and one of another garment of as many vertices
  EXPECT_THROW(gp::MlpBaseline::train(data, c), gp::FileError);
  c.hidden = 16;
  gp::GcnDataset flipped = data;
  for (int f = 0; f < flipped.garment.F.rows(); ++f) std::swap(flipped.garment.F(f, 1), flipped.garment.F(f, 2));
  EXPECT_THROW(gp::MlpBaseline::train(flipped, c), gp::FileError);
}

TEST(GcnTrainer, AModelWithoutItsStateIgnoresTheStateChannels) {
  const gp::TriangleMesh mesh = chestSheet(8);
  const gp::GcnDataset data = syntheticDataset(mesh);
  gp::GcnModel m = randomModel(mesh, 16, 2);
  m.config.state_input = false;
  m.config.delta_output = false;
  gp::fitNormalization(data, m);
  const int n = static_cast<int>(mesh.V.rows());
  MatrixXfR Xg = MatrixXfR::Random(n, gp::kGcnGarmentFeatures);
  const MatrixXfR Xj = MatrixXfR::Random(gp::kNumJoints, gp::kGcnJointFeatures);
  const Eigen::VectorXf Xs = Eigen::VectorXf::Zero(gp::kGcnShapeFeatures);
  gp::GcnWorkspace ws(m);
  MatrixX3fR a(n, 3), b(n, 3);
  gp::gcnForward(m, Xg.data(), Xj.data(), Xs.data(), nullptr, ws, a.data(), 1);
  Xg.leftCols(6) = MatrixXfR::Random(n, 6);  // another state
  gp::gcnForward(m, Xg.data(), Xj.data(), Xs.data(), nullptr, ws, b.data(), 1);
  EXPECT_EQ(a, b);
  Xg.col(6).array() += 1.0f;  // another body velocity does matter
  gp::gcnForward(m, Xg.data(), Xj.data(), Xs.data(), nullptr, ws, b.data(), 1);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-4f);
  // A stateless model that integrates its output is refused.
  m.config.delta_output = true;
  EXPECT_THROW(gp::validateGcnModel(m), gp::InputError);
}

TEST(GcnModelFile, RoundTripsAndRefusesBrokenFiles) {
  const gp::TriangleMesh mesh = chestSheet(10);
  gp::GcnModel m = randomModel(mesh, 30, 9);
  m.garment_name = "sheet";
  m.notes["seed"] = "9";
  const std::string path = gp_test::tmpPath("gcn_roundtrip.h5");
  gp::saveGcnModel(m, path);
  const gp::GcnModel back = gp::loadGcnModel(path);
  EXPECT_EQ(back.table.node, m.table.node);
  EXPECT_EQ(back.garment_rest.F, m.garment_rest.F);
  EXPECT_EQ(back.notes.at("seed"), "9");
  const int n = static_cast<int>(mesh.V.rows());
  ASSERT_TRUE(back.config.shape_input);
  expectSameOutput(m, back);
  // Truncated, empty and foreign files are refused with the path in the message.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = gp_test::tmpPath("gcn_truncated.h5");
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  try {
    gp::loadGcnModel(cut);
    FAIL() << "a truncated model loaded";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("gcn_truncated.h5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gp::loadGcnModel(gp_test::sourcePath("models/mannequin.h5")), gp::FileError);
  // A model whose table does not fit its garment is refused before it is written.
  gp::GcnModel bad = m;
  bad.table.node[5] = n + 24;
  EXPECT_THROW(gp::saveGcnModel(bad, gp_test::tmpPath("gcn_bad.h5")), gp::InputError);
  // The recent-motion lags and their normalization come back; lags that do not increase are refused by name, and
  // so is a file whose lags are not numbers.
  gp::GcnModel with_history = randomModel(mesh, 30, 9, {4, 16, 64});
  const std::string history_path = gp_test::tmpPath("gcn_history.h5");
  gp::saveGcnModel(with_history, history_path);
  const gp::GcnModel history_back = gp::loadGcnModel(history_path);
  EXPECT_EQ(history_back.config.history_lags, (std::vector<int>{4, 16, 64}));
  EXPECT_EQ(history_back.history_scale, with_history.history_scale);
  expectSameOutput(with_history, history_back);
  gp::GcnModel unordered = with_history;
  unordered.config.history_lags = {16, 4, 64};
  try {
    gp::saveGcnModel(unordered, gp_test::tmpPath("gcn_bad_lags.h5"));
    FAIL() << "lags out of order were written";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("history_lags"), std::string::npos) << e.what();
  }
  {
    H5::H5File file(history_path, H5F_ACC_RDWR);
    H5::Group root = file.openGroup("/");
    root.removeAttr("history_lags");
    const std::string lags = "4,x,64";
    H5::StrType type(H5::PredType::C_S1, lags.size() + 1);
    root.createAttribute("history_lags", type, H5::DataSpace(H5S_SCALAR)).write(type, lags);
  }
  try {
    gp::loadGcnModel(history_path);
    FAIL() << "lags that are not numbers loaded";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("history_lags"), std::string::npos) << e.what();
  }
}

TEST(GcnModelFile, FilesFromBeforeTheShapeAndTheEmbeddingLoadWithBothOff) {
  // Models written before shape_input and vertex_embedding existed have neither attribute: they must load as a
  // model without the betas and without the embedding (and run as they did), not be refused or read as on.
  const gp::TriangleMesh mesh = chestSheet(10);
  gp::GcnModelConfig c;
  c.encoder_hidden = 8;
  c.latent = 8;
  c.decoder_hidden = 8;
  c.sampler.size_p = 12;
  c.shape_input = false;
  c.vertex_embedding = 0;
  const gp::GcnModel m = gp::initGcnModel(c, mesh, gp::sampleSubgraphs(graphOf(mesh), c.sampler), 3);
  const std::string path = gp_test::tmpPath("gcn_before_shape.h5");
  gp::saveGcnModel(m, path);
  {
    H5::H5File file(path, H5F_ACC_RDWR);
    H5::Group root = file.openGroup("/");
    root.removeAttr("shape_input");
    root.removeAttr("vertex_embedding");
  }
  const gp::GcnModel back = gp::loadGcnModel(path);
  EXPECT_FALSE(back.config.shape_input);
  EXPECT_EQ(back.config.vertex_embedding, 0);
  expectSameOutput(m, back);
}

}  // namespace
