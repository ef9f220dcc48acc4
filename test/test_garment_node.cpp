// rostests of garment_node: validation (GarmentNode.*, the test publishes the poses), the whole pipeline
// from the CMU file (Pipeline.*), and a skeleton read from tf by tf_pose_source (TfPoseSource.*).

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <deque>
#include <map>
#include <mutex>
#include <set>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_predictor.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"
#include "garment_prediction/core/motion/retarget.h"
#include "garment_prediction/core/body/rotation.h"
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include "ros_test_util.h"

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

using gp_test::waitFor;

garment_prediction::SmplPose pose(double stamp_s, double elbow_rad) {
  garment_prediction::SmplPose p;
  p.header.stamp = ros::Time(stamp_s);
  p.header.frame_id = "world";
  p.pose[3 * 18 + 1] = static_cast<float>(elbow_rad);
  p.trans[1] = 1.1f;
  return p;
}

using gp_test::maxDifference;

/// The numeric values of garment_node's latest diagnostics report (its counts are since the node started).
struct DiagnosticsInbox {
  std::string node = "garment_node";  ///< the reports of this node only
  std::mutex mutex;
  std::map<std::string, double> latest;
  int reports = 0;
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& status : msg->status) {
      if (status.name.find(node) == std::string::npos) continue;
      ++reports;
      for (const auto& kv : status.values) {
        try {
          latest[kv.key] = std::stod(kv.value);
        } catch (const std::exception&) {
        }
      }
    }
  }
  double get(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex);
    return latest[key];
  }
};

TEST(GarmentNode, PublishesTheGarmentWithTheInputsStampAndRejectsBadPoses) {
  ros::NodeHandle nh;
  MeshInbox inbox;
  DiagnosticsInbox diagnostics;
  ros::Subscriber sub = nh.subscribe("garment/mesh", 100, &MeshInbox::onMesh, &inbox);
  ros::Subscriber diag_sub = nh.subscribe("diagnostics", 100, &DiagnosticsInbox::onDiagnostics, &diagnostics);
  ros::Publisher pub = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 100);
  ASSERT_TRUE(waitFor([&] {
    return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0 && diag_sub.getNumPublishers() > 0;
  }, 30.0));
  // What the node must publish: the same garment skinned offline on the same body.
  gp_test::OfflineSkinner skinned(source("models/mannequin.h5"), source("models/long_sleeves.obj"));
  const gp::TriangleMesh& garment = skinned.garment();

  const double t0 = ros::Time::now().toSec();
  pub.publish(pose(t0, -0.5));
  ASSERT_TRUE(waitFor([&] { auto m = inbox.last(); return m && m->header.stamp == ros::Time(t0); }, 10.0));
  auto good = inbox.last();
  EXPECT_EQ(good->triangles.size(), static_cast<size_t>(3 * garment.F.rows()));
  ASSERT_EQ(good->vertices.size(), static_cast<size_t>(garment.V.rows()));
  EXPECT_EQ(good->header.frame_id, "world");
  EXPECT_LT(maxDifference(*good, skinned(pose(t0, -0.5))), 1e-5) << "published vertices differ from the skinner's";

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
  EXPECT_LT(maxDifference(*inbox.last(), skinned(pose(t0 + 3.0, -1.0))), 1e-5);

  // The last good mesh stays published: a new subscriber gets it at once (latched), unchanged.
  MeshInbox late;
  ros::Subscriber late_sub = nh.subscribe("garment/mesh", 1, &MeshInbox::onMesh, &late);
  ASSERT_TRUE(waitFor([&] { return late.size() > 0; }, 10.0));
  EXPECT_EQ(late.last()->header.stamp, ros::Time(t0 + 3.0));
  late_sub.shutdown();

  // Markers are throttled (30 Hz in config/garment.yaml), meshes never: 60 poses at 120 Hz give 60 meshes and at
  // most 30 Hz times the time the node could have spent on them, plus one.
  std::mutex marker_mutex;
  int markers = 0;
  ros::Subscriber marker_sub = nh.subscribe<visualization_msgs::Marker>(
      "garment/marker", 100, [&](const visualization_msgs::Marker::ConstPtr&) {
        std::lock_guard<std::mutex> lock(marker_mutex);
        ++markers;
      });
  ASSERT_TRUE(waitFor([&] { return marker_sub.getNumPublishers() > 0; }, 10.0));
  waitFor([&] { std::lock_guard<std::mutex> lock(marker_mutex); return markers > 0; }, 2.0);  // the latched one
  {
    std::lock_guard<std::mutex> lock(marker_mutex);
    markers = 0;
  }
  const size_t burst_start = inbox.size();
  const ros::WallTime first = ros::WallTime::now();
  for (int k = 1; k <= 60; ++k) {
    pub.publish(pose(t0 + 3.0 + k / 120.0, -1.0 + k / 120.0));
    ros::WallDuration(1.0 / 120.0).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= burst_start + 60; }, 20.0)) << inbox.size() - burst_start;
  waitFor([&] { return false; }, 0.1);  // a marker sent with the last mesh
  const double window_s = (ros::WallTime::now() - first).toSec();
  {
    std::lock_guard<std::mutex> lock(marker_mutex);
    EXPECT_GE(markers, 1);
    EXPECT_LE(markers, 30.0 * window_s + 1.0) << "markers not throttled over " << window_s << " s";
    EXPECT_LT(markers, 60) << "one marker per pose";
  }
  marker_sub.shutdown();

  // Nobody listening: poses are validated and counted but not computed. Published until the node has seen the
  // subscribers leave and counted skipped poses.
  sub.shutdown();
  int skip_phase = 0;
  for (; skip_phase < 400 && diagnostics.get("poses skipped (no subscriber)") < 3; ++skip_phase) {
    pub.publish(pose(t0 + 10.0 + 0.05 * skip_phase, -0.5));
    waitFor([] { return false; }, 0.025);  // paced well below what the node's queue of 16 absorbs
  }
  ASSERT_GE(diagnostics.get("poses skipped (no subscriber)"), 3) << "no pose was skipped";
  // Every pose is accounted for: received = rejected + skipped + computed.
  const double sent = 1 + 4 + 60 + skip_phase;
  ASSERT_TRUE(waitFor([&] { return diagnostics.get("poses received") >= sent - 0.5; }, 10.0))
      << diagnostics.get("poses received") << " of " << sent;
  EXPECT_EQ(diagnostics.get("poses rejected"), 3);
  EXPECT_EQ(diagnostics.get("poses received"), diagnostics.get("poses rejected") +
                                                  diagnostics.get("poses skipped (no subscriber)") +
                                                  diagnostics.get("poses computed"));
  EXPECT_GE(diagnostics.get("poses computed"), 62);
}

/// A pose of a smooth arm swing at time t [s].
garment_prediction::SmplPose swing(double stamp_s, double t_s) {
  garment_prediction::SmplPose p = pose(stamp_s, -0.6 - 0.5 * std::sin(3.0 * t_s));
  p.pose[3 * 16 + 2] = static_cast<float>(-0.9 + 0.4 * std::sin(2.0 * t_s));  // left shoulder
  p.pose[3 * 17 + 2] = static_cast<float>(0.9 - 0.4 * std::sin(2.0 * t_s));   // right shoulder
  return p;
}

/// The GCN garment_node under `ns` (its model from the test's ~gcn_model): its meshes into `inbox`, its poses from
/// the returned publisher, once the node is connected to both.
struct GcnNodeLink {
  std::string model_path;
  MeshInbox inbox;
  ros::Subscriber sub;
  ros::Publisher pub;
  explicit GcnNodeLink(const std::string& ns) {
    ros::NodeHandle nh, pnh("~");
    pnh.getParam("gcn_model", model_path);
    sub = nh.subscribe(ns + "garment/mesh", 1000, &MeshInbox::onMesh, &inbox);
    pub = nh.advertise<garment_prediction::SmplPose>(ns + "smpl_pose", 1000);
  }
  bool connected() {
    return !model_path.empty() &&
           waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 30.0);
  }
};

TEST(GarmentNodeGcn, PublishesWhatGpEvalPredictsForEveryPoseAndRestartsItsState) {
  GcnNodeLink link("");
  ASSERT_TRUE(link.connected());
  const std::string& model_path = link.model_path;
  MeshInbox& inbox = link.inbox;
  ros::Publisher& pub = link.pub;

  // A broad body (the plan's second shape): the poses carry its betas.
  const gp::Betas betas = gp::datasetBodyShape(1);
  auto shaped = [&](double stamp_s, double t_s) {
    garment_prediction::SmplPose p = swing(stamp_s, t_s);
    for (int b = 0; b < gp::kNumBetas; ++b) p.betas[b] = static_cast<float>(betas[b]);
    return p;
  };
  // gp eval's path offline (predictSequence on a body of the poses' shape): what the node must publish.
  auto model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(model_path));
  gp::SmplBody body(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(source("models/mannequin.h5"))));
  const double t0 = ros::Time::now().toSec();
  const int n = 60;
  std::vector<gp::SmplPose> poses;
  for (int k = 0; k < n; ++k) poses.push_back(gp_ros::fromMsg(shaped(t0 + k / 60.0, k / 60.0)));
  body.setShape(poses[0].betas);
  gp::GcnPredictor offline(model, body);
  std::vector<gp::MatrixX3fR> expected;
  gp::predictSequence(offline, poses, expected);
  gp::MatrixX3fR V;

  // 60 poses at 60 Hz: one mesh each, with its stamp, equal to the offline rollout.
  for (int k = 0; k < n; ++k) {
    pub.publish(shaped(t0 + k / 60.0, k / 60.0));
    ros::WallDuration(1.0 / 60.0).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= static_cast<size_t>(n); }, 30.0)) << inbox.size() << " meshes";
  double worst = 0, moved = 0;
  for (int k = 0; k < n; ++k) {
    const auto& mesh = inbox.meshes[k];
    ASSERT_EQ(mesh->header.stamp, ros::Time(t0 + k / 60.0)) << "mesh " << k;
    ASSERT_EQ(mesh->vertices.size(), static_cast<size_t>(model->garment_rest.V.rows()));
    worst = std::max(worst, maxDifference(*mesh, expected[k]));
  }
  moved = double((expected.back() - offline.skinned()).cwiseAbs().maxCoeff());
  EXPECT_EQ(worst, 0.0) << "published vertices differ from gp eval's prediction";
  EXPECT_GT(moved, 1e-3) << "the GCN added nothing to the skinned garment";

  // A NaN pose is rejected and the stream goes on from the state it had.
  auto nan_pose = shaped(t0 + n / 60.0, n / 60.0);
  nan_pose.pose[3 * 5 + 2] = std::nanf("");
  pub.publish(nan_pose);
  pub.publish(shaped(t0 + n / 60.0, n / 60.0));
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= static_cast<size_t>(n + 1); }, 10.0));
  offline.step(gp_ros::fromMsg(shaped(t0 + n / 60.0, n / 60.0)), V);
  EXPECT_EQ(maxDifference(*inbox.last(), V), 0.0);

  // Stamps going back (a looped bag): two are rejected, the third restarts the state from the skinned garment.
  const size_t before = inbox.size();
  for (int k = 0; k < 3; ++k) pub.publish(shaped(t0 - 10.0 + k / 60.0, 0.3 + k / 60.0));
  // One more pose of the new stream marks the end: messages on a topic arrive in order, so what came between is
  // exactly what the three stale poses produced.
  pub.publish(shaped(t0 - 10.0 + 3 / 60.0, 0.3 + 3 / 60.0));
  ASSERT_TRUE(waitFor([&] { auto m = inbox.last(); return m && m->header.stamp == ros::Time(t0 - 10.0 + 3 / 60.0); }, 10.0));
  ASSERT_EQ(inbox.size(), before + 2) << "only the pose that restarts the stream is published";
  EXPECT_EQ(inbox.meshes[before]->header.stamp, ros::Time(t0 - 10.0 + 2 / 60.0));
  offline.start(gp_ros::fromMsg(shaped(t0 - 10.0 + 2 / 60.0, 0.3 + 2 / 60.0)), V);
  EXPECT_EQ(maxDifference(*inbox.meshes[before], V), 0.0) << "the state was not restarted";
  offline.step(gp_ros::fromMsg(shaped(t0 - 10.0 + 3 / 60.0, 0.3 + 3 / 60.0)), V);
  EXPECT_EQ(maxDifference(*inbox.meshes[before + 1], V), 0.0);

  // The body stands still: every pose still gets its mesh with its stamp, the garment gp eval's path gives.
  const size_t still_start = inbox.size();
  for (int k = 4; k < 12; ++k) {
    garment_prediction::SmplPose held = shaped(t0 - 10.0 + k / 60.0, 0.3 + 3 / 60.0);
    pub.publish(held);
    offline.step(gp_ros::fromMsg(held), V);
    ros::WallDuration(1.0 / 60.0).sleep();
  }
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= still_start + 8; }, 10.0)) << inbox.size() - still_start;
  EXPECT_EQ(inbox.last()->header.stamp, ros::Time(t0 - 10.0 + 11 / 60.0));
  EXPECT_EQ(maxDifference(*inbox.last(), V), 0.0) << "a still body's garment differs from gp eval's";
}

// A bag replayed faster than the node computes (here 300 poses of 60 Hz stamps sent at about 1 kHz): with a queue
// for all of them every pose gets its mesh, in order, gp eval's prediction to the bit. Fails with live input's queue
// of 16 (poses dropped, and the meshes after a dropped pose differ).
TEST(GarmentNodeGcn, AReplayFasterThanItComputesLosesNoPoseWithItsQueue) {
  GcnNodeLink link("/replay/");
  ASSERT_TRUE(link.connected());
  MeshInbox& inbox = link.inbox;
  const double t0 = ros::Time::now().toSec();
  const int n = 300;
  std::vector<gp::SmplPose> poses;
  for (int k = 0; k < n; ++k) {
    const garment_prediction::SmplPose msg = swing(t0 + k / 60.0, k / 60.0);
    poses.push_back(gp_ros::fromMsg(msg));
    link.pub.publish(msg);
    ros::WallDuration(0.001).sleep();
  }
  auto model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(link.model_path));
  gp::SmplBody body(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(source("models/mannequin.h5"))));
  gp::GcnPredictor offline(model, body);
  std::vector<gp::MatrixX3fR> expected;
  gp::predictSequence(offline, poses, expected);
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= static_cast<size_t>(n); }, 60.0)) << inbox.size() << " meshes";
  double worst = 0;
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(inbox.meshes[k]->header.stamp, ros::Time(t0 + k / 60.0)) << "mesh " << k;
    worst = std::max(worst, maxDifference(*inbox.meshes[k], expected[k]));
  }
  EXPECT_EQ(worst, 0.0) << "a replayed mesh differs from gp eval's prediction";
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
  // The joint frames go out while someone listens to /tf (the publisher computes them only then).
  std::atomic<int> pelvis_frames{0};
  ros::Subscriber tf_sub = nh.subscribe<tf2_msgs::TFMessage>("/tf", 100, [&](const tf2_msgs::TFMessage::ConstPtr& t) {
    for (const auto& x : t->transforms) pelvis_frames += x.child_frame_id == "smpl/pelvis" ? 1 : 0;
  });
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= 60; }, 60.0)) << "fewer than 60 meshes arrived";
  EXPECT_TRUE(waitFor([&] { return pelvis_frames > 10; }, 10.0)) << pelvis_frames << " pelvis frames on /tf";
  tf_sub.shutdown();
  // garment.launch runs the GCN by default: the mesh is the shipped model's multi-precision trousers.
  const gp::TriangleMesh trousers = gp::loadGcnModel(source("models/trousers_gcn.h5")).garment_rest;
  auto last = inbox.last();
  EXPECT_EQ(last->triangles.size(), static_cast<size_t>(3 * trousers.F.rows()));
  EXPECT_EQ(last->vertices.size(), static_cast<size_t>(trousers.V.rows()));
  EXPECT_EQ(last->header.frame_id, "world");
  // Every mesh carries the stamp of a pose the publisher sent (waited for: the pose may reach this subscriber
  // after the mesh made from it). The first ones may precede our pose subscription.
  const size_t meshes = inbox.size();
  auto matched = [&] {
    std::lock_guard<std::mutex> lock(m);
    std::lock_guard<std::mutex> lock_inbox(inbox.mutex);
    int n = 0;
    for (size_t k = 0; k < meshes; ++k) n += pose_stamps.count(inbox.meshes[k]->header.stamp) ? 1 : 0;
    return n;
  };
  EXPECT_TRUE(waitFor([&] { return matched() >= static_cast<int>(meshes) - 2; }, 10.0)) << matched() << " of " << meshes;
  // The garment moves: the first and last meshes differ.
  double moved = 0;
  for (size_t i = 0; i < last->vertices.size(); ++i) {
    moved = std::max(moved, std::abs(double(last->vertices[i].x - inbox.meshes.front()->vertices[i].x)));
  }
  EXPECT_GT(moved, 0.005);
}

/// Mean vertex distance [m] between a mesh message and vertices in SMPL's frame, converted as the node does.
double meanDistance(const garment_prediction::TriangleMesh& msg, const gp::MatrixX3fR& V_smpl) {
  garment_prediction::TriangleMesh expected;
  gp_ros::fillMeshMsg(V_smpl, {}, msg.header, expected);
  double sum = 0;
  for (size_t i = 0; i < msg.vertices.size(); ++i) {
    const auto& a = msg.vertices[i];
    const auto& b = expected.vertices[i];
    sum += std::sqrt(double((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + (a.z - b.z) * (a.z - b.z)));
  }
  return sum / msg.vertices.size();
}

TEST(GarmentPhysics, TheSimulatedGarmentFollowsThePosesThatDriveIt) {
  // garment.launch model:=physics: cloth_sim_node simulates the trousers on the body driven by /smpl_pose. The test
  // walks the body 0.6 m sideways in 2 cm steps, one pose per simulated frame (it waits for the mesh of each pose
  // before sending the next, so a loaded machine only makes it slower). Each mesh carries the stamp of the pose it
  // was simulated to, and the trousers stay near the skinned trousers at that pose (physics and skinning differ by
  // ~4 cm on average, the eval table); a simulation that ignored the poses would be left 0.6 m behind.
  ros::NodeHandle nh;
  MeshInbox inbox;
  ros::Subscriber sub = nh.subscribe("garment/mesh", 1000, &MeshInbox::onMesh, &inbox);
  ros::Publisher pub = nh.advertise<garment_prediction::SmplPose>("smpl_pose", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }, 30.0));
  const double t0 = ros::Time::now().toSec();
  auto step = [&](int k) {
    garment_prediction::SmplPose p = pose(t0 + k / 30.0, -0.3);
    p.trans[0] = static_cast<float>(0.02 * k);
    return p;
  };
  auto meshOf = [&](int k) {
    std::lock_guard<std::mutex> lock(inbox.mutex);
    for (auto it = inbox.meshes.rbegin(); it != inbox.meshes.rend(); ++it) {
      if ((*it)->header.stamp == step(k).header.stamp) return *it;
    }
    return garment_prediction::TriangleMesh::ConstPtr();
  };
  // The first pose places the garment and the scene ramps onto it (config/scenes/trousers.yaml: 30 frames).
  pub.publish(step(0));
  ASSERT_TRUE(waitFor([&] { return meshOf(0) != nullptr; }, 30.0)) << "no mesh for the first pose";
  const size_t start = inbox.size();
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= start + 40; }, 120.0)) << "the simulation stalled in the ramp";
  const int steps = 30;
  for (int k = 1; k <= steps; ++k) {
    pub.publish(step(k));
    ASSERT_TRUE(waitFor([&] { return meshOf(k) != nullptr; }, 30.0)) << "no mesh with the stamp of pose " << k;
  }
  // Two more frames at the last pose, as a stream would give them.
  const size_t settled = inbox.size();
  ASSERT_TRUE(waitFor([&] { return inbox.size() >= settled + 2; }, 30.0));
  const auto last = inbox.last();
  ASSERT_EQ(last->header.stamp, step(steps).header.stamp);
  const gp::TriangleMesh trousers = gp::loadMesh(source("models/trousers_live.obj"));  // garment.launch's live cut
  ASSERT_EQ(last->vertices.size(), static_cast<size_t>(trousers.V.rows()));
  gp::SmplBody body(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(source("models/mannequin.h5"))));
  gp::GarmentSkinner skinner(body, trousers);
  gp::MatrixX3fR V;
  const gp::SmplPose p = gp_ros::fromMsg(step(steps));
  skinner.skin(p, body.skeleton(p), V);
  const double tracking = meanDistance(*last, V);
  std::printf("physics trousers: %.0f mm from the skinned trousers at their pose after the body moved 600 mm\n",
              1e3 * tracking);
  EXPECT_LT(tracking, 0.1);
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

TEST(ClothSr, EveryCoarseFrameGetsItsFineFlagWithItsStamp) {
  // cloth_sr.launch as shipped (flag, 32 x 32 coarse at 5 substeps, the shipped model): the fine stream runs at the
  // coarse rate because every coarse frame, once the window is full, gives the fine mesh (128 x 128) of the frame
  // two before it, with that frame's stamp. Checked without a clock: every coarse stamp this test saw gets its fine
  // mesh (the node's queue holds 2 s, so a loaded machine delays meshes but loses none).
  ros::NodeHandle nh;
  MeshInbox coarse, fine;
  ros::Subscriber cs = nh.subscribe("cloth/lowres_mesh", 400, &MeshInbox::onMesh, &coarse);
  ros::Subscriber fs = nh.subscribe("cloth/mesh", 400, &MeshInbox::onMesh, &fine);
  ASSERT_TRUE(waitFor([&] { return fine.size() >= 5 && coarse.size() >= 10; }, 60.0)) << "no fine meshes";
  waitFor([] { return false; }, 3.0);
  std::vector<ros::Time> wanted;
  {
    // From the third fine mesh this test received on (the first may be the latched one, and meshes published
    // before its connection existed never reach it) to the newest coarse frame but two (not yet centred).
    std::lock_guard<std::mutex> lock(coarse.mutex);
    std::lock_guard<std::mutex> lock2(fine.mutex);
    const ros::Time first = fine.meshes[2]->header.stamp;
    for (size_t i = 0; i + 2 < coarse.meshes.size(); ++i) {
      if (coarse.meshes[i]->header.stamp >= first) wanted.push_back(coarse.meshes[i]->header.stamp);
    }
  }
  ASSERT_GE(wanted.size(), 60u) << "the simulation does not stream at 30 Hz";
  auto missing = [&] {
    std::lock_guard<std::mutex> lock(fine.mutex);
    std::set<ros::Time> have;
    for (const auto& m : fine.meshes) have.insert(m->header.stamp);
    size_t n = 0;
    for (const ros::Time& t : wanted) n += have.count(t) == 0;
    return n;
  };
  const bool complete = waitFor([&] { return missing() == 0; }, 20.0);
  EXPECT_TRUE(complete) << missing() << " of " << wanted.size() << " coarse frames without a fine mesh";
  if (!complete) {
    std::lock_guard<std::mutex> lock(fine.mutex);
    std::set<ros::Time> have;
    for (const auto& m : fine.meshes) have.insert(m->header.stamp);
    for (size_t i = 0; i < wanted.size(); ++i) {
      if (!have.count(wanted[i])) std::printf("missing: coarse frame %zu (stamp %.3f)\n", i, wanted[i].toSec());
    }
  }
  std::lock_guard<std::mutex> lock(fine.mutex);
  for (const auto& m : fine.meshes) {
    ASSERT_EQ(m->vertices.size(), 128u * 128u);
    ASSERT_EQ(m->triangles.size(), 3u * 2u * 127u * 127u);
    for (const auto& v : m->vertices) ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
  }
  // The flag hangs from its pole, whose top is at 2 m (ROS z up).
  double top = -1e9;
  for (const auto& v : fine.meshes.back()->vertices) top = std::max(top, double(v.z));
  EXPECT_NEAR(top, 2.0, 0.05);
}

/// A flat 32 x 32 coarse flag in ROS's frame, rippled by `phase`.
garment_prediction::TriangleMesh coarseSheet(double stamp_s, double phase) {
  const int n = 32;
  const gp::TriangleMesh grid = gp::makeGrid(n, n, 1.5, 1.0, Eigen::Vector3d(0, 1.0, 0), Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY());
  gp::MatrixX3fR V = grid.V.cast<float>();
  for (int i = 0; i < V.rows(); ++i) V(i, 2) = static_cast<float>(0.05 * std::sin(4.0 * V(i, 0) + phase));
  garment_prediction::TriangleMesh msg;
  std_msgs::Header h;
  h.stamp = ros::Time(stamp_s);
  h.frame_id = "world";
  gp_ros::fillMeshMsg(V, gp_ros::flattenTriangles(grid.F), h, msg);
  return msg;
}

TEST(ClothSr, BadCoarseMeshesAreRejectedAndGapsRestartTheWindow) {
  // The test is the coarse stream. Five frames fill the window; a NaN frame and a mesh whose triangles name missing
  // vertices are rejected (no output, the window intact, the node alive); a gap of one second restarts the window
  // (four frames without output); every output carries the stamp of its window's centre.
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<garment_prediction::TriangleMesh>("cloth/lowres_mesh", 100);
  MeshInbox fine;
  ros::Subscriber fs = nh.subscribe("cloth/mesh", 100, &MeshInbox::onMesh, &fine);
  DiagnosticsInbox diagnostics;
  diagnostics.node = "cloth_sr_node";
  ros::Subscriber ds = nh.subscribe("/diagnostics", 20, &DiagnosticsInbox::onDiagnostics, &diagnostics);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && fs.getNumPublishers() > 0; }, 30.0));
  const double t0 = 1000.0, dt = 1.0 / 30.0;
  int k = 0;
  auto send = [&](const garment_prediction::TriangleMesh& m, size_t expect_fine) {
    pub.publish(m);
    waitFor([&] { return fine.size() >= expect_fine; }, 10.0);
    waitFor([] { return false; }, 0.03);
  };
  for (; k < 5; ++k) send(coarseSheet(t0 + k * dt, 0.1 * k), k < 4 ? 0 : 1);
  ASSERT_EQ(fine.size(), 1u);
  EXPECT_EQ(fine.last()->header.stamp, ros::Time(t0 + 2 * dt));
  garment_prediction::TriangleMesh nan = coarseSheet(t0 + k * dt, 0.1 * k);
  nan.vertices[100].y = std::numeric_limits<float>::quiet_NaN();
  send(nan, 2);
  garment_prediction::TriangleMesh broken = coarseSheet(t0 + k * dt, 0.1 * k);
  broken.triangles[7] = 5000;
  send(broken, 2);
  EXPECT_EQ(fine.size(), 1u) << "a rejected frame produced output";
  send(coarseSheet(t0 + k * dt, 0.1 * k), 2);  // the window continues: frames 1-4 and this one
  ++k;
  ASSERT_EQ(fine.size(), 2u);
  EXPECT_EQ(fine.last()->header.stamp, ros::Time(t0 + 3 * dt));
  // A gap: four frames refill the window, the fifth predicts.
  const double t1 = t0 + 10.0;
  for (int j = 0; j < 5; ++j) send(coarseSheet(t1 + j * dt, 0.1 * j), j < 4 ? 2 : 3);
  ASSERT_EQ(fine.size(), 3u);
  EXPECT_EQ(fine.last()->header.stamp, ros::Time(t1 + 2 * dt));
  ASSERT_TRUE(waitFor([&] { return diagnostics.get("window restarts") >= 1; }, 10.0));
  EXPECT_EQ(diagnostics.get("coarse meshes rejected"), 2);
  EXPECT_EQ(diagnostics.get("coarse meshes received"), 13);
  EXPECT_EQ(fine.last()->vertices.size(), 128u * 128u);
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

namespace {

geometry_msgs::TransformStamped transformMsg(const std::string& parent, const std::string& child, const ros::Time& stamp,
                                             const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform = gp_ros::toTransformMsg(t, q);
  return m;
}

TEST(TfPoseSource, ABvhPlayedOnTfDrivesTheGarmentAsTheBvhDoes) {
  // CMU 01_01 played on tf as a mocap driver would: every joint a frame actor/<name> under its parent (offset and
  // rotation), the root under "mocap" (the BVH's y-up world), itself turned 90 degrees under the z-up "world".
  // tf_pose_source (rest pose: zero rotations, as the BVH's) must give the poses the direct BVH path gives for
  // the same frames, and garment_node the same skinned shirt. Frame f carries the stamp t0 + f / 120 s.
  ros::NodeHandle nh;
  const gp::BvhClip clip = gp::loadBvh("/usr/share/assimp/models/BVH/01_01.bvh");
  gp::SmplBody body(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(source("models/mannequin.h5"))));
  const gp::Motion direct = gp::retargetBvh(clip, gp::loadJointMap(source("config/joint_maps/cmu.yaml")), body);
  const gp::TriangleMesh garment = gp::loadMesh(source("models/long_sleeves.obj"));
  gp::GarmentSkinner skinner(body, garment);

  std::mutex mutex;
  std::map<ros::Time, garment_prediction::SmplPose> poses;
  ros::Subscriber pose_sub = nh.subscribe<garment_prediction::SmplPose>(
      "smpl_pose", 1000, [&](const garment_prediction::SmplPose::ConstPtr& p) {
        std::lock_guard<std::mutex> lock(mutex);
        poses[p->header.stamp] = *p;
      });
  MeshInbox meshes;
  ros::Subscriber mesh_sub = nh.subscribe("garment/mesh", 1000, &MeshInbox::onMesh, &meshes);
  DiagnosticsInbox diagnostics;
  diagnostics.node = "tf_pose_source";
  ros::Subscriber diag_sub = nh.subscribe("diagnostics", 100, &DiagnosticsInbox::onDiagnostics, &diagnostics);
  ASSERT_TRUE(waitFor([&] { return pose_sub.getNumPublishers() > 0 && mesh_sub.getNumPublishers() > 0; }, 30.0));

  tf2_ros::StaticTransformBroadcaster static_tf;
  static_tf.sendTransform(transformMsg("world", "mocap", ros::Time::now(), Eigen::Vector3d(1.0, 2.0, 0.0),
                                       Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()))));
  tf2_ros::TransformBroadcaster tf;
  const double fps = clip.fps;
  const int first = 100, frames = 480;
  const ros::Time t0 = ros::Time::now();
  for (int k = 0; k < frames; ++k) {
    const int f = first + k;
    const ros::Time stamp = t0 + ros::Duration(k / fps);
    std::vector<geometry_msgs::TransformStamped> msgs;
    for (int j = 0; j < clip.numJoints(); ++j) {
      const int p = clip.parents[j];
      msgs.push_back(transformMsg(p < 0 ? "mocap" : "actor/" + clip.names[p], "actor/" + clip.names[j], stamp,
                                  p < 0 ? clip.root_positions[f] : clip.offsets[j], clip.local_rotations[f][j]));
    }
    tf.sendTransform(msgs);
    ros::spinOnce();
    ros::WallDuration(1.0 / fps).sleep();
  }
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(mutex); return poses.size() >= 30; }, 10.0))
      << poses.size() << " poses from tf_pose_source";
  // Its diagnostics: the whole BVH tree read from tf (end sites too), every pose published, none dropped.
  EXPECT_TRUE(waitFor([&] { return diagnostics.get("poses published") >= 30; }, 5.0));
  EXPECT_EQ(diagnostics.get("skeleton frames"), clip.numJoints());
  EXPECT_EQ(diagnostics.get("poses dropped"), 0.0);
  ros::WallDuration(1.0).sleep();
  ros::spinOnce();

  std::lock_guard<std::mutex> lock(mutex);
  const auto frameOf = [&](const ros::Time& stamp) {
    return first + static_cast<int>(std::lround((stamp - t0).toSec() * fps));
  };
  double worst_rad = 0.0, worst_trans_m = 0.0;
  for (const auto& [stamp, msg] : poses) {
    const int f = frameOf(stamp);
    ASSERT_GE(f, first);
    ASSERT_LT(f, first + frames);
    const gp::SmplPose got = gp_ros::fromMsg(msg), want = direct.frames[f];
    for (int j = 0; j < gp::kNumJoints; ++j) {
      worst_rad = std::max(worst_rad, gp::rotationAngleBetween(gp::axisAngleToMatrix(got.jointAxisAngle(j)),
                                                               gp::axisAngleToMatrix(want.jointAxisAngle(j))));
    }
    worst_trans_m = std::max(worst_trans_m, (got.trans_m - want.trans_m).norm());
  }
  std::printf("%zu poses from tf: worst joint rotation %.2e rad, root %.2e m from the direct path\n", poses.size(),
              worst_rad, worst_trans_m);
  // The message carries floats: 1e-4 rad and 10 um is their resolution here, not the retargeting's.
  EXPECT_LT(worst_rad, 1e-4);
  EXPECT_LT(worst_trans_m, 1e-5);
  // The poses move (the clip walks): the test would otherwise pass on a frozen skeleton.
  EXPECT_GT((gp_ros::fromMsg(poses.rbegin()->second).trans_m - gp_ros::fromMsg(poses.begin()->second).trans_m).norm(), 0.2);

  std::lock_guard<std::mutex> lock_meshes(meshes.mutex);
  int compared = 0;
  for (const auto& mesh : meshes.meshes) {
    if (!poses.count(mesh->header.stamp)) continue;
    gp::MatrixX3fR V;
    const gp::SmplPose want = direct.frames[frameOf(mesh->header.stamp)];
    skinner.skin(want, body.skeleton(want), V);
    EXPECT_LT(maxDifference(*mesh, V), 1e-4) << "mesh at " << mesh->header.stamp;
    ++compared;
  }
  std::printf("%d meshes compared with the shirt skinned on the direct path's poses\n", compared);
  EXPECT_GE(compared, 20);
}

}  // namespace
