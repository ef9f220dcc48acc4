#pragma once
// The only place that knows both the core's types and the messages. Stateless; SMPL -> ROS frames here.

#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp_ros {

/// Message -> core pose (float -> double; no validation: use gp::checkPose).
gp::SmplPose fromMsg(const garment_prediction::SmplPose& msg);

/// Core pose -> message.
garment_prediction::SmplPose toMsg(const gp::SmplPose& pose, const std_msgs::Header& header, const std::string& body_id);

/// A translation and rotation as a tf transform (the inverse of fromMsg below).
geometry_msgs::Transform toTransformMsg(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation);

/// A tf transform as an isometry (the quaternion normalized; a zero one gives NaN, for the consumer's check).
Eigen::Isometry3d fromMsg(const geometry_msgs::Transform& t);

/// Triangle indices of F as the message's flat uint32 list.
std::vector<uint32_t> flattenTriangles(const gp::MatrixX3iR& F);

/// Fills `msg` with vertices V (SMPL frame, #V x 3 [m]) converted to ROS's frame, the given triangles and
/// header. Reuses msg's storage: after the first call no allocation happens for the same vertex count.
void fillMeshMsg(const gp::MatrixX3fR& V_smpl, const std::vector<uint32_t>& triangles, const std_msgs::Header& header,
                 garment_prediction::TriangleMesh& msg);

/// A mesh message (ROS frame) as core vertices in SMPL's frame and faces. Returns "" on success, else what is wrong
/// (no vertices, a triangle list not a multiple of 3 or an index out of range); V and F are then unspecified.
/// Non-finite coordinates are not checked here (the consumer decides what to do with them).
std::string meshFromMsg(const garment_prediction::TriangleMesh& msg, gp::MatrixX3fR& V_smpl, gp::MatrixX3iR& F);

/// Fills a TRIANGLE_LIST marker (one point per face corner, ROS frame) with a fixed ns/id and colour.
void fillTriangleMarker(const gp::MatrixX3fR& V_smpl, const gp::MatrixX3iR& F, const std_msgs::Header& header,
                        const std::string& ns, int id, const std_msgs::ColorRGBA& color,
                        visualization_msgs::Marker& marker);

/// The 24 joint frames of a skeleton as transforms parent_frame -> prefix/<joint name>, ROS frame.
std::vector<geometry_msgs::TransformStamped> jointTransforms(const gp::Skeleton& skeleton, const std_msgs::Header& header,
                                                             const std::string& prefix);

std_msgs::ColorRGBA makeColor(const std::vector<double>& rgba);

}  // namespace gp_ros
