#include "garment_prediction/ros/msg_conversion.h"

#include "garment_prediction/core/body/frames.h"

namespace gp_ros {

gp::SmplPose fromMsg(const garment_prediction::SmplPose& msg) {
  gp::SmplPose p;
  for (int k = 0; k < gp::kNumBetas; ++k) p.betas[k] = msg.betas[k];
  for (int k = 0; k < gp::kPoseDim; ++k) p.pose_rad[k] = msg.pose[k];
  for (int k = 0; k < 3; ++k) p.trans_m[k] = msg.trans[k];
  return p;
}

garment_prediction::SmplPose toMsg(const gp::SmplPose& pose, const std_msgs::Header& header, const std::string& body_id) {
  garment_prediction::SmplPose msg;
  msg.header = header;
  msg.body_id = body_id;
  for (int k = 0; k < gp::kNumBetas; ++k) msg.betas[k] = static_cast<float>(pose.betas[k]);
  for (int k = 0; k < gp::kPoseDim; ++k) msg.pose[k] = static_cast<float>(pose.pose_rad[k]);
  for (int k = 0; k < 3; ++k) msg.trans[k] = static_cast<float>(pose.trans_m[k]);
  return msg;
}

geometry_msgs::Transform toTransformMsg(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation) {
  geometry_msgs::Transform t;
  t.translation.x = translation.x();
  t.translation.y = translation.y();
  t.translation.z = translation.z();
  t.rotation.x = rotation.x();
  t.rotation.y = rotation.y();
  t.rotation.z = rotation.z();
  t.rotation.w = rotation.w();
  return t;
}

Eigen::Isometry3d fromMsg(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return T;
}

std::vector<uint32_t> flattenTriangles(const gp::MatrixX3iR& F) {
  std::vector<uint32_t> out(F.size());
  for (int i = 0; i < F.size(); ++i) out[i] = static_cast<uint32_t>(F.data()[i]);
  return out;
}

void fillMeshMsg(const gp::MatrixX3fR& V, const std::vector<uint32_t>& triangles, const std_msgs::Header& header,
                 garment_prediction::TriangleMesh& msg) {
  msg.header = header;
  msg.vertices.resize(V.rows());
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3f p = gp::smplToRos<float>(V.row(i).transpose());
    msg.vertices[i].x = p.x();
    msg.vertices[i].y = p.y();
    msg.vertices[i].z = p.z();
  }
  if (msg.triangles.size() != triangles.size()) msg.triangles = triangles;
}

std::string meshFromMsg(const garment_prediction::TriangleMesh& msg, gp::MatrixX3fR& V, gp::MatrixX3iR& F) {
  if (msg.vertices.empty()) return "the mesh has no vertices";
  if (msg.triangles.empty() || msg.triangles.size() % 3 != 0) {
    return "the triangle list has " + std::to_string(msg.triangles.size()) + " indices, not a positive multiple of 3";
  }
  const size_t n = msg.vertices.size();
  V.resize(static_cast<Eigen::Index>(n), 3);
  for (size_t i = 0; i < n; ++i) {
    const auto& p = msg.vertices[i];
    V.row(i) = gp::rosToSmpl<float>(Eigen::Vector3f(p.x, p.y, p.z)).transpose();
  }
  const size_t nf = msg.triangles.size() / 3;
  if (static_cast<size_t>(F.rows()) != nf) F.resize(static_cast<Eigen::Index>(nf), 3);
  for (size_t f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = msg.triangles[3 * f + k];
      if (v >= n) return "triangle " + std::to_string(f) + " names vertex " + std::to_string(v) + " of " + std::to_string(n);
      F(f, k) = static_cast<int>(v);
    }
  }
  return "";
}

void fillTriangleMarker(const gp::MatrixX3fR& V, const gp::MatrixX3iR& F, const std_msgs::Header& header,
                        const std::string& ns, int id, const std_msgs::ColorRGBA& color,
                        visualization_msgs::Marker& marker) {
  marker.header = header;
  marker.ns = ns;
  marker.id = id;
  marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
  marker.action = visualization_msgs::Marker::ADD;
  marker.pose.orientation.w = 1.0;
  marker.scale.x = marker.scale.y = marker.scale.z = 1.0;
  marker.color = color;
  marker.frame_locked = false;
  marker.points.resize(F.size());
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f p = gp::smplToRos<float>(V.row(F(f, k)).transpose());
      geometry_msgs::Point& point = marker.points[3 * f + k];
      point.x = p.x();
      point.y = p.y();
      point.z = p.z();
    }
  }
}

std::vector<geometry_msgs::TransformStamped> jointTransforms(const gp::Skeleton& skeleton, const std_msgs::Header& header,
                                                             const std::string& prefix) {
  std::vector<geometry_msgs::TransformStamped> out(gp::kNumJoints);
  const Eigen::Matrix3d R = gp::rosFromSmpl();
  for (int j = 0; j < gp::kNumJoints; ++j) {
    geometry_msgs::TransformStamped& t = out[j];
    t.header = header;
    t.child_frame_id = prefix + "/" + gp::smplJointNames()[j];
    const Eigen::Vector3d p = gp::smplToRos<double>(skeleton.jointPosition(j));
    // Joint axes expressed in ROS's convention, so a joint frame at rest is aligned with the world frame.
    t.transform = toTransformMsg(p, Eigen::Quaterniond(R * skeleton.world_T_joint[j].linear() * R.transpose()));
  }
  return out;
}

std_msgs::ColorRGBA makeColor(const std::vector<double>& rgba) {
  std_msgs::ColorRGBA c;
  c.r = rgba.size() > 0 ? rgba[0] : 0.8;
  c.g = rgba.size() > 1 ? rgba[1] : 0.8;
  c.b = rgba.size() > 2 ? rgba[2] : 0.8;
  c.a = rgba.size() > 3 ? rgba[3] : 1.0;
  return c;
}

}  // namespace gp_ros
