// Garments: the shipped meshes, binding to the body, and skinning.

#include <cstdio>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/garment/garment_generator.h"
#include "garment_prediction/core/garment/garment_openings.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/body/smpl_joints.h"
#include "test_util.h"

namespace {

/// Number of closed boundary loops of a mesh.
int boundaryLoops(const gp::TriangleMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::map<int, std::vector<int>> adj;
  for (const auto& e : count) {
    if (e.second == 1) {
      adj[e.first.first].push_back(e.first.second);
      adj[e.first.second].push_back(e.first.first);
    }
  }
  std::set<int> seen;
  int loops = 0;
  for (const auto& v : adj) {
    if (seen.count(v.first)) continue;
    ++loops;
    std::vector<int> stack = {v.first};
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      if (!seen.insert(x).second) continue;
      for (int y : adj[x]) stack.push_back(y);
    }
  }
  return loops;
}

struct GarmentCase {
  std::string name;
  int paper_vertices;
  int openings;
};

class ShippedGarment : public testing::TestWithParam<GarmentCase> {};

TEST_P(ShippedGarment, IsACleanOpenManifoldAtThePapersScale) {
  const gp::TriangleMesh& g = gp_test::garment(GetParam().name);
  EXPECT_NO_THROW(gp::validateMesh(g, GetParam().name, 1e-8));
  EXPECT_TRUE(gp::isManifoldOriented(g));
  EXPECT_NEAR(static_cast<double>(g.V.rows()), GetParam().paper_vertices, 0.1 * GetParam().paper_vertices);
  EXPECT_EQ(boundaryLoops(g), GetParam().openings);  // hem, collar, cuffs / waist and leg hems
  // Well-shaped triangles: no sliver below 15 degrees on 99.9 % of the faces.
  int slivers = 0;
  for (int f = 0; f < g.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = g.V.row(g.F(f, k)), b = g.V.row(g.F(f, (k + 1) % 3)), c = g.V.row(g.F(f, (k + 2) % 3));
      const double angle = std::acos(std::clamp((b - a).normalized().dot((c - a).normalized()), -1.0, 1.0));
      if (angle < 15.0 * M_PI / 180.0) {
        ++slivers;
        break;
      }
    }
  }
  EXPECT_LT(slivers, g.F.rows() / 1000 + 1);
}

TEST_P(ShippedGarment, BindsOutsideTheBodyWithSmallOffsets) {
  gp::SmplBody body(gp_test::mannequin());
  const gp::TriangleMesh& g = gp_test::garment(GetParam().name);
  const gp::GarmentBinding b = gp::bindGarment(body, g.V);
  ASSERT_EQ(b.body_face.size(), g.V.rows());
  EXPECT_LT(b.max_distance_m, 0.08);
  // Offsets point away from the body: outside the analytic surface.
  int inside = 0;
  for (int i = 0; i < g.V.rows(); ++i) {
    const double d = gp::unionDistance(body.model().primitives, g.V.row(i).transpose(), gp::MannequinConfig().blend_m);
    inside += d < 0 ? 1 : 0;
    ASSERT_NEAR(b.barycentric.row(i).sum(), 1.0, 1e-12);
    ASSERT_GE(b.barycentric.row(i).minCoeff(), 0.0);
    ASSERT_NEAR(b.weights.weight.row(i).sum(), 1.0, 1e-12);
  }
  EXPECT_EQ(inside, 0);
}

INSTANTIATE_TEST_SUITE_P(Garments, ShippedGarment,
                         testing::Values(GarmentCase{"long_sleeves", 9700, 4}, GarmentCase{"short_sleeves", 7700, 4},
                                         GarmentCase{"trousers", 4700, 3}),
                         [](const auto& info) { return info.param.name; });

TEST(GarmentSkinner, ZeroPoseGivesTheRestGarment) {
  gp::SmplBody body(gp_test::mannequin());
  gp::GarmentSkinner skinner(body, gp_test::garment("long_sleeves"));
  const gp::SmplPose zero;
  gp::MatrixX3fR V;
  skinner.skin(zero, body.skeleton(zero), V);
  EXPECT_LT((V.cast<double>() - gp_test::garment("long_sleeves").V).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(GarmentSkinner, AnElbowBendTurnsTheSleeveRigidlyAndLeavesTheRest) {
  // The left elbow bent by 90 degrees: a sleeve vertex bound wholly to the forearm chain turns rigidly about the
  // elbow, one with no weight there stays put. Ignored, shuffled or mis-indexed weights fail this; the zero pose
  // above passes with any weights.
  gp::SmplBody body(gp_test::mannequin());
  const gp::TriangleMesh& rest = gp_test::garment("long_sleeves");
  gp::GarmentSkinner skinner(body, rest);
  const int elbow = gp::smplJointIndex("left_elbow");
  const std::set<int> forearm = {elbow, gp::smplJointIndex("left_wrist"), gp::smplJointIndex("left_hand")};
  gp::SmplPose pose;
  pose.pose_rad.segment<3>(3 * elbow) = Eigen::Vector3d(0, -M_PI / 2, 0);
  gp::MatrixX3fR V;
  skinner.skin(pose, body.skeleton(pose), V);
  const Eigen::Matrix3d R = gp::axisAngleToMatrix(Eigen::Vector3d(0, -M_PI / 2, 0));
  const Eigen::Vector3d c = body.restJoints().row(elbow).transpose();
  const gp::SparseWeights& W = skinner.binding().weights;
  int rigid = 0, still = 0;
  for (int i = 0; i < rest.V.rows(); ++i) {
    double w = 0.0;
    for (int k = 0; k < gp::kMaxInfluences; ++k) w += forearm.count(W.joint(i, k)) ? W.weight(i, k) : 0.0;
    const Eigen::Vector3d v = rest.V.row(i).transpose(), x = V.row(i).cast<double>().transpose();
    if (w > 1.0 - 1e-9) {
      EXPECT_LT((x - (R * (v - c) + c)).norm(), 1e-5) << "forearm vertex " << i;
      ++rigid;
    } else if (w == 0.0) {
      EXPECT_LT((x - v).norm(), 1e-5) << "vertex " << i << " off the forearm moved";
      ++still;
    }
  }
  EXPECT_GT(rigid, 100);
  EXPECT_GT(still, 5000);
}

TEST(GarmentSkinner, PoseBlendShapesMoveTheGarmentWithTheBodyUnderIt) {
  // The official SMPL path: a body with pose blend shapes (here the mannequin given random ones). The skinner
  // blends only the body vertices it is bound to; the garment must equal the one anchored on the whole blended
  // body (SmplBody's path, tested against literal SMPL in test_body) and then skinned.
  auto model = std::make_shared<gp::BodyModel>(*gp_test::mannequin());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  model->posedirs = Eigen::MatrixXd::NullaryExpr(3 * model->numVertices(), gp::kPoseFeatureDim,
                                                 [&]() { return 0.002 * u(rng); });
  gp::SmplBody body(model), plain(gp_test::mannequin());
  ASSERT_TRUE(body.hasPoseBlendShapes());
  const gp::TriangleMesh& rest = gp_test::garment("long_sleeves");
  gp::GarmentSkinner skinner(body, rest), plain_skinner(plain, rest);
  gp::SmplPose pose;
  for (int k = 3; k < gp::kPoseDim; ++k) pose.pose_rad[k] = 0.3 * u(rng);
  const gp::Skeleton skeleton = body.skeleton(pose);
  gp::MatrixX3fR V, V_plain;
  skinner.skin(pose, skeleton, V);
  plain_skinner.skin(pose, skeleton, V_plain);

  gp::MatrixX3dR B = body.restVertices();
  body.addPoseBlendShapes(pose, B);
  const gp::GarmentBinding& bind = skinner.binding();
  gp::MatrixX3dR G(rest.V.rows(), 3);
  for (int i = 0; i < G.rows(); ++i) {
    G.row(i) = bind.offset_m.row(i);
    for (int k = 0; k < 3; ++k) G.row(i) += bind.barycentric(i, k) * B.row(model->faces(bind.body_face[i], k));
  }
  gp::MatrixX3dR expected(G.rows(), 3);
  gp::skinLinearBlend(G, bind.weights, skeleton.skinning, expected);
  EXPECT_LT((V.cast<double>() - expected).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_GT((V - V_plain).cwiseAbs().maxCoeff(), 5e-3) << "the blend shapes did not reach the garment";
}

TEST(GarmentSkinner, GarmentKeepsItsOffsetFromTheMovingBody) {
  // On the CMU walk, every garment vertex stays near its anchor on the skinned body: skinning moves the anchor
  // and the offset together, so |garment - anchor| grows only where the skinning blends joints.
  gp::SmplBody body(gp_test::mannequin());
  gp::GarmentSkinner skinner(body, gp_test::garment("long_sleeves"));
  gp::MotionSourceConfig config;
  config.joint_map_path = gp_test::sourcePath("config/joint_maps/cmu.yaml");
  const gp::Motion m = gp::openMotion("/usr/share/assimp/models/BVH/01_01.bvh", body, config);
  const auto& bind = skinner.binding();
  const auto& F = body.model().faces;
  gp::MatrixX3fR G;
  gp::MatrixX3dR B;
  double worst_stretch = 0.0;
  for (size_t f = 0; f < m.frames.size(); f += 250) {
    const gp::Skeleton s = body.skeleton(m.frames[f]);
    skinner.skin(m.frames[f], s, G);
    body.posedVertices(m.frames[f], s, B);
    ASSERT_TRUE(G.allFinite());
    for (int i = 0; i < G.rows(); ++i) {
      const int t = bind.body_face[i];
      const Eigen::Vector3d anchor = bind.barycentric(i, 0) * B.row(F(t, 0)) + bind.barycentric(i, 1) * B.row(F(t, 1)) +
                                     bind.barycentric(i, 2) * B.row(F(t, 2));
      const double d = (G.row(i).cast<double>().transpose() - anchor).norm();
      worst_stretch = std::max(worst_stretch, d - bind.offset_m.row(i).norm());
    }
  }
  EXPECT_LT(worst_stretch, 0.03);
}

TEST(GarmentSkinner, FollowsBodyShape) {
  gp::SmplBody body(gp_test::mannequin());
  gp::GarmentSkinner skinner(body, gp_test::garment("trousers"));
  gp::Betas betas = gp::Betas::Zero();
  betas[0] = 2.0;  // taller by 12 %
  body.setShape(betas);
  skinner.refreshShape();
  gp::SmplPose pose;
  pose.betas = betas;
  gp::MatrixX3fR V;
  skinner.skin(pose, body.skeleton(pose), V);
  const auto& V0 = gp_test::garment("trousers").V;
  const double h0 = V0.col(1).maxCoeff() - V0.col(1).minCoeff();
  const double h1 = V.col(1).maxCoeff() - V.col(1).minCoeff();
  EXPECT_NEAR(h1 / h0, 1.12, 0.01);
}

TEST(GarmentSkinner, OnAShapedBodyTheGarmentIsTheTemplatesCarriedToTheShape) {
  // Every path from poses to a garment (the node, gp eval, the datasets' features) constructs its skinner on a body
  // already shaped; the truth binds at the template and carries the garment (cloth_scene.h fit_to_body). Binding at
  // the shaped body instead puts a shirt made for the template around a broader body: it differs by millimetres.
  gp::SmplBody shaped(gp_test::mannequin()), reshaped(gp_test::mannequin());
  gp::Betas betas = gp::Betas::Zero();
  betas[0] = 1.0;
  betas[1] = -1.5;
  shaped.setShape(betas);
  const gp::TriangleMesh& shirt = gp_test::garment("long_sleeves");
  gp::GarmentSkinner on_shaped(shaped, shirt), carried(reshaped, shirt),
      as_shaped(shaped, shirt, gp::BindingBody::kCurrentShape);
  reshaped.setShape(betas);
  carried.refreshShape();
  gp::SmplPose pose;
  pose.betas = betas;
  pose.pose_rad[3 * 16 + 2] = -0.8;
  gp::MatrixX3fR a, b, c;
  on_shaped.skin(pose, shaped.skeleton(pose), a);
  carried.skin(pose, reshaped.skeleton(pose), b);
  as_shaped.skin(pose, shaped.skeleton(pose), c);
  EXPECT_EQ(a, b);
  EXPECT_GT((a - c).rowwise().norm().maxCoeff(), 0.002) << "the shape changes nothing here: the test shows nothing";
}

TEST(GarmentGenerator, LongSleevesReachPastTheWristAsWideAsTheSleeve) {
  // The cuff is cut cuff_past_wrist_m past the wrist joint (a T-pose sleeve rides up as the arms come down), through
  // a tube as wide as the forearm's: fails if the option is not honoured, or if the hand's cone is left out of the
  // sleeve (the cut then crosses the closing cap of the forearm's tube: a narrower opening).
  const gp::BodyModel& body = *gp_test::mannequin();
  const Eigen::MatrixXd J = body.j_regressor * body.v_template;
  const double side = J(20, 0) > 0.0 ? 1.0 : -1.0;
  for (const double past : {0.03, -0.04}) {
    gp::GarmentConfig config;
    config.target_vertices = 2500;
    config.remesh_iterations = 3;
    config.cuff_past_wrist_m = past;
    const gp::TriangleMesh g = gp::makeGarment(body, config);
    std::map<std::pair<int, int>, int> faces_of_edge;
    for (int f = 0; f < g.F.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int a = g.F(f, k), b = g.F(f, (k + 1) % 3);
        ++faces_of_edge[{std::min(a, b), std::max(a, b)}];
      }
    }
    std::set<int> cuff;
    for (const auto& [edge, count] : faces_of_edge) {
      for (const int v : {edge.first, edge.second}) {
        if (count == 1 && side * g.V(v, 0) > side * J(18, 0)) cuff.insert(v);
      }
    }
    ASSERT_GT(cuff.size(), 10u);
    const Eigen::Vector3d wrist = J.row(20), axis = (Eigen::Vector3d(J.row(22)) - wrist).normalized();
    double along = 0.0, radius = 0.0;
    for (const int v : cuff) {
      const Eigen::Vector3d d = Eigen::Vector3d(g.V.row(v)) - wrist;
      along += d.dot(axis) / cuff.size();
      radius += (d - d.dot(axis) * axis).norm() / cuff.size();
    }
    EXPECT_NEAR(along, past, 0.004) << past;
    EXPECT_GT(radius, 0.045) << past;
    std::printf("cuff %+.3f m past the wrist: %.4f m along the hand, opening radius %.4f m\n", past, along, radius);
  }
}

TEST(GarmentOpenings, RiseAlongTheBoneTheySitOnNotInTheWorld) {
  // A 5 cm tube around the left forearm, open at both ends: two openings, on the forearm, not risen at rest. Carried
  // by the bent elbow they stay (fails if measured in the world frame); slid 2 cm toward the elbow, they rise 2 cm
  // (fails on the sign, or on loops merged into one); slid 12 cm up the straight arm, past the elbow onto the upper
  // arm, 12 cm (fails if measured along the forearm alone).
  gp::SmplBody body(gp_test::mannequin());
  const gp::Skeleton rest = body.skeleton(gp::SmplPose{});
  const Eigen::Vector3d elbow = rest.jointPosition(18), wrist = rest.jointPosition(20);
  const Eigen::Vector3d axis = (wrist - elbow).normalized();
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  const int around = 12, along = 10;
  gp::TriangleMesh tube;
  tube.V.resize(around * along, 3);
  tube.F.resize(2 * around * (along - 1), 3);
  for (int a = 0; a < along; ++a) {
    for (int k = 0; k < around; ++k) {
      const double phi = 2.0 * M_PI * k / around, s = 0.2 + 0.7 * a / (along - 1);
      tube.V.row(a * around + k) =
          (elbow + s * (wrist - elbow) + 0.05 * (std::cos(phi) * u + std::sin(phi) * w)).transpose();
      if (a + 1 == along) continue;
      const int i = a * around + k, j = a * around + (k + 1) % around;
      tube.F.row(2 * (a * around + k)) << i, j, j + around;
      tube.F.row(2 * (a * around + k) + 1) << i, j + around, i + around;
    }
  }
  const std::vector<gp::GarmentOpening> openings = gp::findGarmentOpenings(tube.V, tube.F, rest);
  ASSERT_EQ(openings.size(), 2u);
  for (const gp::GarmentOpening& o : openings) {
    EXPECT_EQ(o.vertices.size(), static_cast<size_t>(around));
    EXPECT_EQ(o.chain[1], 18);
    EXPECT_EQ(o.chain[2], 20);
    EXPECT_NEAR(gp::openingRiseM(o, tube.V, rest), 0.0, 1e-12);
  }
  const gp::MatrixX3dR up_the_arm = tube.V.rowwise() - 0.12 * axis.transpose();
  // (The rest arm's bones are nearly in line: the proximal opening's arc on the upper arm is 12 cm to within them.)
  for (const gp::GarmentOpening& o : openings) EXPECT_NEAR(gp::openingRiseM(o, up_the_arm, rest), 0.12, 0.002);
  EXPECT_THROW(gp::openingRiseM(openings[1], tube.V.topRows(5), rest), gp::InputError);
  gp::SmplPose bent;
  bent.pose_rad.segment<3>(3 * 18) = Eigen::Vector3d(0.0, 1.5, 0.0);
  const gp::Skeleton posed = body.skeleton(bent);
  gp::MatrixX3dR carried(tube.V.rows(), 3);
  for (int i = 0; i < tube.V.rows(); ++i) {
    carried.row(i) = (posed.skinning[18] * Eigen::Vector3d(tube.V.row(i))).transpose();
  }
  ASSERT_GT((carried - tube.V).rowwise().norm().maxCoeff(), 0.1);
  const Eigen::Vector3d posed_axis = (posed.jointPosition(20) - posed.jointPosition(18)).normalized();
  const gp::MatrixX3dR slid = carried.rowwise() - 0.02 * posed_axis.transpose();
  for (const gp::GarmentOpening& o : openings) {
    EXPECT_NEAR(gp::openingRiseM(o, carried, posed), 0.0, 1e-9);
    EXPECT_NEAR(gp::openingRiseM(o, slid, posed), 0.02, 1e-9);
  }
  gp::MatrixX3iR bad = tube.F;
  bad(0, 0) = static_cast<int>(tube.V.rows());
  EXPECT_THROW(gp::findGarmentOpenings(tube.V, bad, rest), gp::InputError);
}

TEST(GarmentGenerator, MakesEveryStyleAtARequestedResolution) {
  for (const std::string style : {"long_sleeves", "short_sleeves", "trousers"}) {
    gp::GarmentConfig config;
    config.style = gp::parseGarmentStyle(style);
    config.target_vertices = 1500;
    config.remesh_iterations = 3;
    const gp::TriangleMesh g = gp::makeGarment(*gp_test::mannequin(), config);
    EXPECT_TRUE(gp::isManifoldOriented(g)) << style;
    EXPECT_NEAR(static_cast<double>(g.V.rows()), 1500.0, 250.0) << style;
  }
  EXPECT_THROW(gp::parseGarmentStyle("poncho"), gp::InputError);
}

}  // namespace
