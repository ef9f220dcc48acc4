#pragma once
// Shared by the rostests' gtest binaries (test_garment_node.cpp, test_crowd.cpp): spinning until a condition, and
// what garment_node must publish for a pose when it skins.

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_test {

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

/// Largest coordinate difference between a mesh message and vertices in SMPL's frame, converted as the node does.
inline double maxDifference(const garment_prediction::TriangleMesh& msg, const gp::MatrixX3fR& V_smpl) {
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

/// The shipped garment skinned offline on the shipped mannequin: what garment_node with model skinning publishes.
class OfflineSkinner {
 public:
  OfflineSkinner(const std::string& body_path, const std::string& garment_path)
      : garment_(gp::loadMesh(garment_path)),
        body_(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(body_path))),
        skinner_(body_, garment_) {}
  const gp::TriangleMesh& garment() const { return garment_; }
  gp::MatrixX3fR operator()(const garment_prediction::SmplPose& msg) {
    const gp::SmplPose p = gp_ros::fromMsg(msg);
    gp::MatrixX3fR V;
    skinner_.skin(p, body_.skeleton(p), V);
    return V;
  }

 private:
  gp::TriangleMesh garment_;
  gp::SmplBody body_;
  gp::GarmentSkinner skinner_;
};

}  // namespace gp_test
