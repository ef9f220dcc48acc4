// rostests of several bodies (crowd.test): crowd.launch's bodies, each its own namespace, motion and garment state in
// one nodelet manager, their markers apart on one topic; garment_node serving the body_ids of one pose topic; and
// the message pool that lets nodelets pass meshes by pointer.

#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <vector>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/ros/garment_node.h"
#include "garment_prediction/ros/message_pool.h"
#include "garment_prediction/ros/msg_conversion.h"
#include "ros_test_util.h"

namespace {

std::string source(const std::string& rel) { return std::string(GP_SOURCE_DIR) + "/" + rel; }

using gp_test::waitFor;

/// Messages of one topic, kept (the test reads them after the spin).
template <class M>
struct Inbox {
  std::mutex mutex;
  std::vector<typename M::ConstPtr> messages;
  void on(const typename M::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    messages.push_back(m);
  }
  size_t size() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages.size();
  }
  std::vector<typename M::ConstPtr> all() {
    std::lock_guard<std::mutex> lock(mutex);
    return messages;
  }
};

/// The mean of a mesh's ROS y (SMPL's x, along which crowd.launch offsets the bodies).
double meanY(const garment_prediction::TriangleMesh& m) {
  double y = 0;
  for (const auto& v : m.vertices) y += v.y;
  return y / std::max<size_t>(1, m.vertices.size());
}

// Fails if the bodies share a namespace or a state (a mesh stamped with the other body's pose), if their poses are
// not offset (the bodies on top of each other), or if their markers reach the shared topic under one namespace
// (rviz would show one body).
TEST(Crowd, EveryBodyHasItsOwnPosesMeshesAndMarkersSideBySide) {
  ros::NodeHandle nh;
  std::array<Inbox<garment_prediction::SmplPose>, 2> poses;
  std::array<Inbox<garment_prediction::TriangleMesh>, 2> meshes;
  Inbox<visualization_msgs::Marker> markers;
  std::vector<ros::Subscriber> subs;
  for (int b = 0; b < 2; ++b) {
    const std::string ns = "/body" + std::to_string(b);
    subs.push_back(nh.subscribe(ns + "/smpl_pose", 1000, &Inbox<garment_prediction::SmplPose>::on, &poses[b]));
    subs.push_back(nh.subscribe(ns + "/garment/mesh", 1000, &Inbox<garment_prediction::TriangleMesh>::on, &meshes[b]));
  }
  subs.push_back(nh.subscribe("/crowd/marker", 100, &Inbox<visualization_msgs::Marker>::on, &markers));
  ASSERT_TRUE(waitFor([&] { return meshes[0].size() >= 30 && meshes[1].size() >= 30 && markers.size() >= 8; }, 60.0))
      << meshes[0].size() << " and " << meshes[1].size() << " meshes, " << markers.size() << " markers";
  std::array<double, 2> y{};
  for (int b = 0; b < 2; ++b) {
    std::set<ros::Time> mine, theirs;
    for (const auto& p : poses[b].all()) mine.insert(p->header.stamp);
    for (const auto& p : poses[1 - b].all()) theirs.insert(p->header.stamp);
    const auto got = meshes[b].all();
    int own = 0, other = 0;
    for (const auto& m : got) {
      own += static_cast<int>(mine.count(m->header.stamp));
      other += static_cast<int>(theirs.count(m->header.stamp) && !mine.count(m->header.stamp));
    }
    // A mesh or two of poses sent before the test subscribed to them.
    EXPECT_GE(own, static_cast<int>(got.size()) - 2) << "body" << b << "'s meshes not of its own poses";
    EXPECT_EQ(other, 0) << "body" << b << "'s meshes of the other body's poses";
    for (const auto& p : poses[b].all()) EXPECT_EQ(p->body_id, "body" + std::to_string(b));
    y[b] = meanY(*got.back());
  }
  // Started 2 m apart along SMPL's x (crowd.launch's spacing_m, ROS y), each motion from over the origin; in the
  // seconds measured they wander less than a metre across.
  EXPECT_GT(std::abs(y[1] - y[0]), 1.0) << y[0] << " " << y[1];
  std::set<std::string> namespaces;
  for (const auto& m : markers.all()) namespaces.insert(m->ns);
  for (const std::string ns : {"/body0/garment", "/body0/body", "/body1/garment", "/body1/body"}) {
    EXPECT_EQ(namespaces.count(ns), 1u) << ns << " missing on /crowd/marker";
  }
}

garment_prediction::SmplPose pose(const std::string& body_id, double stamp_s, double elbow_rad) {
  garment_prediction::SmplPose p;
  p.header.stamp = ros::Time(stamp_s);
  p.header.frame_id = "world";
  p.body_id = body_id;
  p.pose[3 * 18 + 1] = static_cast<float>(elbow_rad);
  p.trans[1] = 1.1f;
  return p;
}

// Fails if the body_ids share one state (each mesh would follow the last pose of either), if the meshes are not on
// their bodies' topics, or if a body past max_bodies is served.
TEST(Crowd, OnePoseTopicOfTwoBodyIdsGivesEachBodyItsOwnGarment) {
  ros::NodeHandle nh;
  std::map<std::string, Inbox<garment_prediction::TriangleMesh>> inbox;
  std::vector<ros::Subscriber> subs;
  for (const std::string id : {"a", "b", "c"}) {
    subs.push_back(nh.subscribe("/multi/garment/" + gp_ros::bodyTopicName(id) + "/mesh", 100,
                                &Inbox<garment_prediction::TriangleMesh>::on, &inbox[id]));
  }
  ros::Publisher pub = nh.advertise<garment_prediction::SmplPose>("/multi/smpl_pose", 100);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0; }, 30.0));
  gp_test::OfflineSkinner skinned(source("models/mannequin.h5"), source("models/long_sleeves.obj"));
  const double t0 = ros::Time::now().toSec();
  std::map<std::string, garment_prediction::SmplPose> last;
  for (int k = 0; k < 20; ++k) {
    for (const auto& [id, elbow] : std::map<std::string, double>{{"a", -0.2 - 0.05 * k}, {"b", 0.3 + 0.04 * k}}) {
      last[id] = pose(id, t0 + k / 30.0, elbow);
      pub.publish(last[id]);
    }
    ros::WallDuration(1.0 / 30.0).sleep();
  }
  pub.publish(pose("c", t0 + 1.0, 0.0));
  ASSERT_TRUE(waitFor([&] {
    for (const std::string id : {"a", "b"}) {
      const auto all = inbox[id].all();
      if (all.empty() || all.back()->header.stamp != last[id].header.stamp) return false;
    }
    return true;
  }, 20.0));
  waitFor([] { return false; }, 0.5);  // time for a mesh of c, which must not come
  for (const std::string id : {"a", "b"}) {
    const auto got = inbox[id].all().back();
    ASSERT_EQ(got->vertices.size(), static_cast<size_t>(skinned.garment().V.rows()));
    EXPECT_LT(gp_test::maxDifference(*got, skinned(last[id])), 1e-5)
        << "body " << id << "'s mesh is not its own last pose's";
  }
  EXPECT_EQ(inbox["c"].size(), 0u) << "a third body served with max_bodies 2";
}

// Fails if the pool hands out a message a subscriber still holds (it would change under the subscriber) or makes a
// new one every time (an allocation per mesh).
TEST(MessagePool, HandsOutOnlyMessagesNobodyHoldsAndReusesThem) {
  gp_ros::MessagePool<garment_prediction::TriangleMesh> pool;
  auto first = pool.next();
  first->vertices.resize(10);
  const garment_prediction::TriangleMesh* address = first.get();
  auto held = first;  // a subscriber keeps it
  first.reset();
  auto second = pool.next();
  EXPECT_NE(second.get(), address);
  second.reset();
  held.reset();
  auto third = pool.next();
  EXPECT_EQ(third.get(), address);
  EXPECT_EQ(pool.size(), 2u);
  for (int k = 0; k < 10; ++k) pool.next();
  EXPECT_EQ(pool.size(), 2u);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_crowd");
  return RUN_ALL_TESTS();
}
