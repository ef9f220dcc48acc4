// rostests of garment_node: validation (GarmentNode.*, the test publishes the poses) and the whole pipeline
// from the CMU file (Pipeline.*).

#include <cmath>
#include <deque>
#include <mutex>
#include <set>

#include <gtest/gtest.h>
#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/body_model.h"
#include "garment_prediction/core/learn/gcn_predictor.h"
#include "garment_prediction/core/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"
#include "garment_prediction/core/multiprecision_sequence.h"
#include <visualization_msgs/Marker.h>

namespace {

std::string source(const std::string& rel) { return std::string(GP_SOURCE_DIR) + "/" + rel; }

struct MeshInbox {
  std::mutex mutex;
  std::deque<garment_prediction::TriangleMesh::ConstPtr> meshes;
  void onMesh(const garment_prediction::TriangleMesh::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    meshes.push_back(m);
  }
  size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return meshes.size();
  }
  garment_prediction::TriangleMesh::ConstPtr last() {
    std::lock_guard<std::mutex> lock(mutex);
    return meshes.empty() ? nullptr : meshes.back();
  }
};

/// Spins until pred() or the timeout [s]; returns pred().
template <typename Pred>
bool waitFor(Pred pred, double timeout_s) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout_s);
  while (!pred() && ros::WallTime::now() < end && ros::ok()) {
    ros::spinOnce();
    ros::WallDuration(0.005).sleep();
  }
  return pred();
}

garment_prediction::SmplPose pose(double stamp_s, double elbow_rad) {
  garment_prediction::SmplPose p;
  p.header.stamp = ros::Time(stamp_s);
  p.header.frame_id = "world";
  p.pose[3 * 18 + 1] = static_cast<float>(elbow_rad);
  p.trans[1] = 1.1f;
  return p;
}

TEST(GarmentNode, PublishesTheGarmentWithTheInputsStampAndRejectsBadPoses) {
  ros::NodeHandle nh;
  MeshInbox inbox;
  ros::Subscriber sub = nh.subscribe("garment/mesh", 100, &MeshInbox::onMesh, &inbox);
  ros::Publisher pub = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 30.0));
  const gp::TriangleMesh garment = gp::loadMesh(source("models/long_sleeves.obj"));

  const double t0 = ros::Time::now().toSec();
  pub.publish(pose(t0, -0.5));
  ASSERT_TRUE(waitFor([&] { auto m = inbox.last(); return m && m->header.stamp == ros::Time(t0); }, 10.0));
  auto good = inbox.last();
  EXPECT_EQ(good->triangles.size(), static_cast<size_t>(3 * garment.F.rows()));
  EXPECT_EQ(good->vertices.size(), static_cast<size_t>(garment.V.rows()));
  EXPECT_EQ(good->header.frame_id, "world");
  for (const auto& v : good->vertices) ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));

  // NaN in a joint, then a stamp going backwards, then an absurd translation: no mesh for any of them.
  const size_t before = inbox.size();
  auto nan_pose = pose(t0 + 1.0, -0.5);
  nan_pose.pose[3 * 5 + 2] = std::nanf("");
  pub.publish(nan_pose);
  pub.publish(pose(t0 - 5.0, -0.5));
  auto far = pose(t0 + 2.0, 0.0);
  far.trans[0] = 1e6f;
  pub.publish(far);
  // A valid pose after them is processed; every mesh up to it must be the earlier good one or this one.
  pub.publish(pose(t0 + 3.0, -1.0));
  ASSERT_TRUE(waitFor([&] { auto m = inbox.last(); return m && m->header.stamp == ros::Time(t0 + 3.0); }, 10.0));
  EXPECT_EQ(inbox.size(), before + 1) << "a rejected pose produced a mesh";
  EXPECT_NE(inbox.last()->vertices[0].x, 0.0f);

  // The last good mesh stays published: a new subscriber gets it at once (latched), unchanged.
  MeshInbox late;
  ros::Subscriber late_sub = nh.subscribe("garment/mesh", 1, &MeshInbox::onMesh, &late);
  ASSERT_TRUE(waitFor([&] { return late.size() > 0; }, 10.0));
  EXPECT_EQ(late.last()->header.stamp, ros::Time(t0 + 3.0));
}

/// A pose of a smooth arm swing at time t [s].
garment_prediction::SmplPose swing(double stamp_s, double t_s) {
  garment_prediction::SmplPose p = pose(stamp_s, -0.6 - 0.5 * std::sin(3.0 * t_s));
  p.pose[3 * 16 + 2] = static_cast<float>(-0.9 + 0.4 * std::sin(2.0 * t_s));  // left shoulder
  p.pose[3 * 17 + 2] = static_cast<float>(0.9 - 0.4 * std::sin(2.0 * t_s));   // right shoulder
  return p;
}

/// Largest coordinate difference between a mesh message and vertices in SMPL's frame, converted as the node does.
double maxDifference(const garment_prediction::TriangleMesh& msg, const gp::MatrixX3fR& V_smpl) {
  garment_prediction::TriangleMesh expected;
  gp_ros::fillMeshMsg(V_smpl, {}, msg.header, expected);
  double d = 0;
  for (size_t i = 0; i < msg.vertices.size(); ++i) {
    d = std::max({d, std::abs(double(msg.vertices[i].x - expected.vertices[i].x)),
                  std::abs(double(msg.vertices[i].y - expected.vertices[i].y)),
                  std::abs(double(msg.vertices[i].z - expected.vertices[i].z))});
  }
  return d;
}

TEST(GarmentNodeGcn, PublishesTheGcnGarmentForEveryPoseAndRestartsItsState) {
  ros::NodeHandle nh, pnh("~");
  std::string model_path;
  ASSERT_TRUE(pnh.getParam("gcn_model", model_path));
  MeshInbox inbox;
  ros::Subscriber sub = nh.subscribe("garment/mesh", 1000, &MeshInbox::onMesh, &inbox);
  ros::Publisher pub = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 1000);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 30.0));

  // The same predictor offline: what the node must publish, pose for pose.
  auto model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(model_path));
  gp::SmplBody body(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(source("models/mannequin.h5"))));
  gp::GcnPredictor offline(model, body);
  gp::MatrixX3fR V;

  // 60 poses at 60 Hz: one mesh each, with its stamp, equal to the offline rollout.
  const double t0 = ros::Time::now().toSec();
  const int n = 60;
  for (int k = 0; k < n; ++k) {
    pub.publish(swing(t0 + k / 60.0, k / 60.0));
    ros::WallDuration(1.0 / 60.0).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= static_cast<size_t>(n); }, 30.0)) << inbox.size() << " meshes";
  double worst = 0, moved = 0;
  for (int k = 0; k < n; ++k) {
    const auto& mesh = inbox.meshes[k];
    ASSERT_EQ(mesh->header.stamp, ros::Time(t0 + k / 60.0)) << "mesh " << k;
    ASSERT_EQ(mesh->vertices.size(), static_cast<size_t>(model->garment_rest.V.rows()));
    const gp::SmplPose p = gp_ros::fromMsg(swing(t0 + k / 60.0, k / 60.0));
    if (k == 0) offline.reset(p);
    offline.step(p, V);
    worst = std::max(worst, maxDifference(*mesh, V));
    moved = std::max(moved, double((V - offline.skinned()).cwiseAbs().maxCoeff()));
  }
  EXPECT_LT(worst, 1e-5) << "published vertices differ from the GCN's";
  EXPECT_GT(moved, 1e-3) << "the GCN added nothing to the skinned garment";

  // A NaN pose is rejected and the stream goes on from the state it had.
  auto nan_pose = swing(t0 + n / 60.0, n / 60.0);
  nan_pose.pose[3 * 5 + 2] = std::nanf("");
  pub.publish(nan_pose);
  pub.publish(swing(t0 + n / 60.0, n / 60.0));
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= static_cast<size_t>(n + 1); }, 10.0));
  offline.step(gp_ros::fromMsg(swing(t0 + n / 60.0, n / 60.0)), V);
  EXPECT_LT(maxDifference(*inbox.last(), V), 1e-5);

  // Stamps going back (a looped bag): two are rejected, the third restarts the state from the skinned garment.
  const size_t before = inbox.size();
  for (int k = 0; k < 3; ++k) pub.publish(swing(t0 - 10.0 + k / 60.0, 0.3 + k / 60.0));
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= before + 1; }, 10.0));
  waitFor([] { return false; }, 0.3);
  EXPECT_EQ(inbox.size(), before + 1) << "only the pose that restarts the stream is published";
  EXPECT_EQ(inbox.last()->header.stamp, ros::Time(t0 - 10.0 + 2 / 60.0));
  const gp::SmplPose restart = gp_ros::fromMsg(swing(t0 - 10.0 + 2 / 60.0, 0.3 + 2 / 60.0));
  offline.reset(restart);
  offline.step(restart, V);
  EXPECT_LT(maxDifference(*inbox.last(), V), 1e-5) << "the state was not restarted";
}

TEST(Pipeline, CmuMotionDrivesTheGarment) {
  ros::NodeHandle nh;
  MeshInbox inbox;
  std::mutex m;
  std::set<ros::Time> pose_stamps;
  ros::Subscriber sub = nh.subscribe("garment/mesh", 1000, &MeshInbox::onMesh, &inbox);
  ros::Subscriber poses = nh.subscribe<garment_prediction::SmplPose>(
      "smpl_pose", 1000, [&](const garment_prediction::SmplPose::ConstPtr& p) {
        std::lock_guard<std::mutex> lock(m);
        pose_stamps.insert(p->header.stamp);
      });
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= 60; }, 60.0)) << "fewer than 60 meshes arrived";
  // garment.launch runs the GCN by default: the mesh is the shipped model's multi-precision trousers.
  const gp::TriangleMesh trousers = gp::loadGcnModel(source("models/trousers_gcn.h5")).garment_rest;
  auto last = inbox.last();
  EXPECT_EQ(last->triangles.size(), static_cast<size_t>(3 * trousers.F.rows()));
  EXPECT_EQ(last->vertices.size(), static_cast<size_t>(trousers.V.rows()));
  EXPECT_EQ(last->header.frame_id, "world");
  // Every mesh carries the stamp of a pose the publisher sent.
  waitFor([] { return false; }, 0.2);
  std::lock_guard<std::mutex> lock(m);
  int matched = 0;
  for (const auto& mesh : inbox.meshes) matched += pose_stamps.count(mesh->header.stamp) ? 1 : 0;
  EXPECT_GE(matched, static_cast<int>(inbox.meshes.size()) - 2);  // the first ones may precede our pose subscription
  // The garment moves: the first and last meshes differ.
  double moved = 0;
  for (size_t i = 0; i < last->vertices.size(); ++i) {
    moved = std::max(moved, std::abs(double(last->vertices[i].x - inbox.meshes.front()->vertices[i].x)));
  }
  EXPECT_GT(moved, 0.005);
}

TEST(ClothSim, FlagStreamsOnTheLowResTopic) {
  ros::NodeHandle nh;
  MeshInbox inbox;
  ros::Subscriber sub = nh.subscribe("cloth/lowres_mesh", 100, &MeshInbox::onMesh, &inbox);
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= 10; }, 60.0)) << "fewer than 10 cloth meshes arrived";
  auto last = inbox.last();
  EXPECT_EQ(last->vertices.size(), 16u * 16u);
  EXPECT_EQ(last->triangles.size(), 3u * 2u * 15u * 15u);
  EXPECT_EQ(last->header.frame_id, "world");
  for (const auto& v : last->vertices) ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
  // The flag moves in the wind and hangs from its pole at 1 to 2 m (ROS z up).
  double moved = 0.0, top = -1e9;
  for (size_t i = 0; i < last->vertices.size(); ++i) {
    moved = std::max(moved, std::abs(double(last->vertices[i].y - inbox.meshes.front()->vertices[i].y)));
    top = std::max(top, double(last->vertices[i].z));
  }
  EXPECT_GT(moved, 0.001);
  EXPECT_NEAR(top, 2.0, 0.05);
}

TEST(SequencePlayer, PublishesTheRegionLabels) {
  ros::NodeHandle nh, pnh("~");
  std::string file;
  ASSERT_TRUE(pnh.getParam("file", file));
  const gp::MultiPrecisionSequence mp = gp::loadMultiPrecision(file);
  MeshInbox inbox;
  std::mutex mutex;
  visualization_msgs::Marker::ConstPtr marker;
  ros::Subscriber sub = nh.subscribe("multiprecision/mesh", 10, &MeshInbox::onMesh, &inbox);
  ros::Subscriber marker_sub = nh.subscribe<visualization_msgs::Marker>(
      "multiprecision/marker", 2, [&](const visualization_msgs::Marker::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        marker = m;
      });
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= 3 && marker; }, 30.0)) << "the player published too little";
  const auto last = inbox.last();
  ASSERT_EQ(last->vertices.size(), static_cast<size_t>(mp.sequence.rest.V.rows()));
  ASSERT_EQ(last->values.size(), mp.labels.size());
  for (size_t i = 0; i < mp.labels.size(); ++i) EXPECT_EQ(last->values[i], static_cast<float>(mp.labels[i])) << i;
  EXPECT_EQ(last->triangles.size(), 3u * mp.sequence.rest.F.rows());
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(marker->colors.size(), marker->points.size());
  EXPECT_EQ(marker->points.size(), 3u * mp.sequence.rest.F.rows());
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_garment_node");
  return RUN_ALL_TESTS();
}
