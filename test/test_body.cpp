// Body model: SMPL forward pass, the mannequin's regressor, blend shapes and analytic surface.

#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "test_util.h"

namespace {

using gp::MatrixX3dR;

/// Independent, literal SMPL (Loper et al. 2015, eqs. 1-4) with dense weights and 4x4 matrices.
MatrixX3dR referenceSmpl(const gp::BodyModel& m, const gp::SmplPose& pose) {
  const int V = m.numVertices();
  Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(m.v_template.data(), 3 * V) + m.shapedirs * pose.betas;
  MatrixX3dR Vs = Eigen::Map<MatrixX3dR>(v.data(), V, 3);
  const Eigen::MatrixXd J = m.j_regressor * Vs;
  std::vector<Eigen::Matrix3d> R(gp::kNumJoints);
  Eigen::VectorXd feature(gp::kPoseFeatureDim);
  for (int j = 0; j < gp::kNumJoints; ++j) {
    const Eigen::Vector3d aa = pose.pose_rad.segment<3>(3 * j);
    R[j] = aa.norm() > 0 ? Eigen::AngleAxisd(aa.norm(), aa.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    if (j > 0) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) feature[9 * (j - 1) + 3 * r + c] = R[j](r, c) - (r == c ? 1.0 : 0.0);
    }
  }
  v += m.posedirs * feature;
  std::vector<Eigen::Matrix4d> G(gp::kNumJoints);
  for (int j = 0; j < gp::kNumJoints; ++j) {
    Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
    local.topLeftCorner<3, 3>() = R[j];
    const int p = m.parents[j];
    local.topRightCorner<3, 1>() = p < 0 ? Eigen::Vector3d(J.row(j).transpose()) : Eigen::Vector3d((J.row(j) - J.row(p)).transpose());
    G[j] = p < 0 ? local : Eigen::Matrix4d(G[p] * local);
  }
  MatrixX3dR out(V, 3);
  for (int i = 0; i < V; ++i) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Zero();
    for (int j = 0; j < gp::kNumJoints; ++j) {
      Eigen::Matrix4d A = G[j];
      A.topRightCorner<3, 1>() -= G[j].topLeftCorner<3, 3>() * J.row(j).transpose();
      T += m.weights(i, j) * A;
    }
    const Eigen::Vector4d p = T * Eigen::Vector4d(v[3 * i], v[3 * i + 1], v[3 * i + 2], 1.0);
    out.row(i) = (p.head<3>() + pose.trans_m).transpose();
  }
  return out;
}

/// A small random SMPL-format model with non-zero pose and shape blend shapes (4 influences per vertex).
gp::BodyModel syntheticModel(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int V = 60;
  gp::BodyModel m;
  m.v_template.resize(V, 3);
  for (int i = 0; i < V; ++i) m.v_template.row(i) << u(rng) * 0.5, u(rng), u(rng) * 0.2;
  m.faces.resize(V - 2, 3);
  for (int f = 0; f < V - 2; ++f) m.faces.row(f) << f, f + 1, f + 2;
  m.weights.setZero(V, gp::kNumJoints);
  for (int i = 0; i < V; ++i) {
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const int j = (i * 7 + k * 5) % gp::kNumJoints;
      const double w = 0.1 + std::abs(u(rng));
      m.weights(i, j) += w;
      sum += w;
    }
    m.weights.row(i) /= sum;
  }
  m.j_regressor.setZero(gp::kNumJoints, V);
  for (int j = 0; j < gp::kNumJoints; ++j) {
    for (int k = 0; k < 3; ++k) m.j_regressor(j, (j * 2 + k * 11) % V) = 1.0 / 3;
  }
  m.posedirs = Eigen::MatrixXd::NullaryExpr(3 * V, gp::kPoseFeatureDim, [&]() { return 0.01 * u(rng); });
  m.shapedirs = Eigen::MatrixXd::NullaryExpr(3 * V, gp::kNumBetas, [&]() { return 0.02 * u(rng); });
  return m;
}

gp::SmplPose randomPose(unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  gp::SmplPose p;
  for (int k = 0; k < gp::kPoseDim; ++k) p.pose_rad[k] = scale * u(rng);
  for (int k = 0; k < gp::kNumBetas; ++k) p.betas[k] = 2.0 * u(rng);
  p.trans_m << u(rng), u(rng), u(rng);
  return p;
}

TEST(SmplBody, ZeroPoseGivesTheRestMesh) {
  gp::SmplBody body(gp_test::mannequin());
  const gp::SmplPose zero;
  MatrixX3dR V;
  body.posedVertices(zero, body.skeleton(zero), V);
  EXPECT_LT((V - body.model().v_template).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SmplBody, MatchesLiteralSmplWithBlendShapes) {
  auto model = std::make_shared<const gp::BodyModel>(syntheticModel(3));
  ASSERT_TRUE(model->hasPoseBlendShapes());
  gp::SmplBody body(model);
  for (unsigned s = 0; s < 5; ++s) {
    const gp::SmplPose pose = randomPose(100 + s, 0.8);
    body.setShape(pose.betas);
    MatrixX3dR V;
    body.posedVertices(pose, body.skeleton(pose), V);
    const MatrixX3dR ref = referenceSmpl(*model, pose);
    EXPECT_LT((V - ref).cwiseAbs().maxCoeff(), 1e-10) << "pose " << s;
  }
}

TEST(SmplBody, PoseBlendShapesAreApplied) {
  // Values written out by hand, not the code's feature: posedirs holds two non-zero coefficients, vertex 0's x
  // on the left elbow's R(0, 1) and vertex 1's y (times 2) on its R(0, 0) - 1. An elbow turn by theta about z has
  // R(0, 1) = -sin(theta), R(0, 0) - 1 = cos(theta) - 1; the root's turn must add nothing (SMPL leaves it out).
  // R instead of R - I, a transposed R, the root counted as joint 0 of the feature or a row/column swap all fail.
  auto model = std::make_shared<gp::BodyModel>(syntheticModel(5));
  model->posedirs.setZero();
  const int elbow = 18, column = 9 * (elbow - 1);
  model->posedirs(3 * 0 + 0, column + 3 * 0 + 1) = 1.0;
  model->posedirs(3 * 1 + 1, column + 3 * 0 + 0) = 2.0;
  gp::SmplBody body(model);
  ASSERT_TRUE(body.hasPoseBlendShapes());
  const double theta = 0.7;
  gp::SmplPose pose;
  pose.pose_rad.segment<3>(3 * elbow) = Eigen::Vector3d(0, 0, theta);
  pose.pose_rad.head<3>() = Eigen::Vector3d(0.4, -0.2, 0.9);
  MatrixX3dR V = body.restVertices();
  body.addPoseBlendShapes(pose, V);
  MatrixX3dR expected = body.restVertices();
  expected(0, 0) += -std::sin(theta);
  expected(1, 1) += 2.0 * (std::cos(theta) - 1.0);
  EXPECT_LT((V - expected).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(SmplBody, ElbowRotationMovesExactlyItsSubtree) {
  gp::SmplBody body(gp_test::mannequin());
  const auto& m = body.model();
  gp::SmplPose pose;
  const int elbow = gp::smplJointIndex("left_elbow");
  pose.pose_rad.segment<3>(3 * elbow) = Eigen::Vector3d(0, -M_PI / 2, 0);
  MatrixX3dR V;
  body.posedVertices(pose, body.skeleton(pose), V);
  const Eigen::Matrix3d R = gp::axisAngleToMatrix(Eigen::Vector3d(0, -M_PI / 2, 0));
  const Eigen::Vector3d c = body.restJoints().row(elbow).transpose();
  int still = 0, rigid = 0;
  for (int i = 0; i < m.numVertices(); ++i) {
    const double w = m.weights(i, elbow) + m.weights(i, gp::smplJointIndex("left_wrist")) +
                     m.weights(i, gp::smplJointIndex("left_hand"));
    const Eigen::Vector3d v = m.v_template.row(i).transpose();
    if (w == 0.0) {
      EXPECT_LT((V.row(i).transpose() - v).norm(), 1e-12) << "vertex " << i << " outside the forearm moved";
      ++still;
    } else if (w > 1.0 - 1e-12) {
      EXPECT_LT((V.row(i).transpose() - (R * (v - c) + c)).norm(), 1e-9) << "forearm vertex " << i;
      ++rigid;
    }
  }
  EXPECT_GT(still, 3000);
  EXPECT_GT(rigid, 100);
}

TEST(Mannequin, RegressorReproducesJointsAndFollowsShape) {
  gp::SmplBody body(gp_test::mannequin());
  const auto J0 = gp::mannequinRestJoints();
  EXPECT_LT((body.restJoints() - J0).cwiseAbs().maxCoeff(), 1e-9);
  // beta0 scales the whole body about the floor point; an affine regressor must follow exactly.
  gp::Betas betas = gp::Betas::Zero();
  betas[0] = 1.5;
  body.setShape(betas);
  const double s = 1.0 + 0.06 * 1.5;
  const Eigen::RowVector3d floor(0, -1.17, 0);
  for (int j = 0; j < gp::kNumJoints; ++j) {
    const Eigen::RowVector3d expected = floor + s * (J0.row(j) - floor);
    EXPECT_LT((body.restJoints().row(j) - expected).norm(), 1e-9) << gp::smplJointNames()[j];
  }
  const auto& V = body.restVertices();
  const auto& V0 = body.model().v_template;
  EXPECT_NEAR(V.col(1).maxCoeff() - V.col(1).minCoeff(), s * (V0.col(1).maxCoeff() - V0.col(1).minCoeff()), 1e-9);
}

TEST(Mannequin, RegressedJointsMoveWithEveryShapeAsTheConesAtThemDo) {
  // A cone that starts at a joint is posed about that joint: for every shape coefficient the regressed joint must land
  // where the cone's own shape direction puts its end, or the posed cones part at the joints. Fails on a regressor
  // that only reproduces the template's joints (the model shipped before this test: 1.5 mm apart).
  gp::SmplBody body(gp_test::mannequin());
  const auto J0 = gp::mannequinRestJoints();
  const std::vector<gp::BodyPrimitive>& cones = body.model().primitives;
  int compared = 0;
  for (int k = 0; k < 8; ++k) {
    gp::Betas betas = gp::Betas::Zero();
    betas[k] = 1.0;
    body.setShape(betas);
    const std::vector<gp::BodyPrimitive> shaped = gp::shapedPrimitives(cones, betas);
    for (size_t c = 0; c < cones.size(); ++c) {
      const int j = cones[c].joint;
      if ((cones[c].a_m - J0.row(j).transpose()).norm() > 1e-12) continue;
      ++compared;
      EXPECT_LT((shaped[c].a_m - body.restJoints().row(j).transpose()).norm(), 1e-9)
          << "beta" << k << ", " << gp::smplJointNames()[j];
    }
  }
  EXPECT_GE(compared, 8 * 12);
}

TEST(Mannequin, GirthCoefficientThickensTheBody) {
  gp::SmplBody body(gp_test::mannequin());
  const auto& V0 = body.model().v_template;
  // Width of the waist band (|y - spine1| < 2 cm) before and after beta1 = 2.
  auto waistWidth = [](const MatrixX3dR& V) {
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < V.rows(); ++i) {
      if (std::abs(V(i, 1) + 0.10) < 0.02) {
        lo = std::min(lo, V(i, 0));
        hi = std::max(hi, V(i, 0));
      }
    }
    return hi - lo;
  };
  const double w0 = waistWidth(V0);
  gp::Betas betas = gp::Betas::Zero();
  betas[1] = 2.0;
  body.setShape(betas);
  const double w1 = waistWidth(body.restVertices());
  EXPECT_GT(w1, w0 * 1.1);
  EXPECT_LT(w1, w0 * 1.4);
}

TEST(Mannequin, SurfaceIsTheAnalyticZeroSetAndWatertight) {
  const auto& m = *gp_test::mannequin();
  const gp::MannequinConfig config;
  double worst = 0.0;
  for (int i = 0; i < m.numVertices(); ++i) {
    worst = std::max(worst, std::abs(gp::unionDistance(m.primitives, m.v_template.row(i).transpose(), config.blend_m)));
  }
  EXPECT_LT(worst, 0.004) << "mesh vertices must lie within 4 mm of the analytic surface";
  gp::TriangleMesh mesh{m.v_template, m.faces};
  EXPECT_EQ(gp::countBoundaryEdges(mesh), 0);
  EXPECT_TRUE(gp::isManifoldOriented(mesh));
  // Outward orientation: positive signed volume.
  double volume = 0.0;
  for (int f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.v_template.row(m.faces(f, 0)), b = m.v_template.row(m.faces(f, 1)),
                          c = m.v_template.row(m.faces(f, 2));
    volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_GT(volume, 0.04);  // a 1.78 m mannequin: tens of litres
  EXPECT_LT(volume, 0.12);
}

TEST(Mannequin, BuildIsReproducibleAndSized) {
  // Two fresh `gp make-body` runs give identical models (the models/ files are made this way).
  const std::string a = gp_test::tmpPath("body_a.h5"), b = gp_test::tmpPath("body_b.h5");
  for (const std::string& out : {a, b}) {
    ASSERT_EQ(std::system((std::string(GP_BIN_DIR) + "/gp make-body --vertices 1500 --out " + out + " > /dev/null 2>&1").c_str()), 0);
  }
  const gp::BodyModel ma = gp::loadBodyModel(a), mb = gp::loadBodyModel(b);
  ASSERT_EQ(ma.numVertices(), mb.numVertices());
  EXPECT_EQ(ma.v_template, mb.v_template);
  EXPECT_EQ(ma.weights, mb.weights);
  EXPECT_GT(ma.numVertices(), 1000);
  EXPECT_LT(ma.numVertices(), 2500);
}

TEST(Rotation, AxisAngleRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector3d aa(u(rng), u(rng), u(rng));
    aa *= (k % 4 == 0 ? 1e-14 : 3.0) / aa.norm() * std::abs(u(rng));
    const Eigen::Vector3d back = gp::matrixToAxisAngle(gp::axisAngleToMatrix(aa));
    EXPECT_LT((gp::axisAngleToMatrix(back) - gp::axisAngleToMatrix(aa)).norm(), 1e-9);
    EXPECT_LE(back.norm(), M_PI + 1e-12);
  }
}

}  // namespace
