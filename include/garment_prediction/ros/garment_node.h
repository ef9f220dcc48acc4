#pragma once
// garment_node: /smpl_pose -> garment on /garment/mesh and /garment/marker (+ body marker), by the subgraph GCN on
// the garment's multi-precision mesh (model "gcn") or by skinning the bound garment ("skinning"). The per-pose
// work is gp::GarmentStream (core/runtime/garment_stream.h: validation, reshaping beyond a betas tolerance, the GCN's
// restarts and fallbacks); this node adds the topics. A rejected pose is logged (throttled) and counted, and the
// last good outputs stay published (the topics are latched). Nothing is computed for topics nobody listens to.
// Diagnostics: counts of every kind, latency, and the time spent per pose. Messages go out by pointer (zero-copy
// between nodelets in one manager, src/ros/nodelets.cpp); the markers' namespace is the node's namespace, so the
// markers of several bodies remapped onto one topic stay apart in rviz (crowd.launch).
// One topic of several bodies (a multi-person pose estimator's body_ids): with max_bodies > 1 each body_id gets its
// own garment state (a GarmentStream of its own shape and GCN state) and its mesh on garment/<body>/mesh (<body>:
// bodyTopicName), its markers on the shared marker topics in its own namespace. With max_bodies 1 (the default) a
// new body_id restarts the one state and the mesh stays on garment/mesh.

#include <map>
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <std_msgs/ColorRGBA.h>
#include <visualization_msgs/Marker.h>
#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"
#include "garment_prediction/ros/message_pool.h"
#include "garment_prediction/core/runtime/garment_stream.h"
#include "garment_prediction/ros/rate_stats.h"

namespace gp_ros {

struct GarmentNodeConfig {
  std::string model = "gcn";          ///< garment predictor: "gcn" (the subgraph GCN) or "skinning" (LBS only)
  std::string gcn_model_path;         ///< model "gcn": the trained model (.h5, gp train-gcn) made for `garment_path`
  gp::GarmentStreamConfig stream;     ///< threads, restarts, betas tolerance, pose limits and body_id
  std::string body_model_path;        ///< body model .h5
  std::string garment_path;           ///< garment mesh (OBJ or any format assimp reads), rest pose on that body
  std::string frame_id;               ///< output frame; empty = the input pose's frame
  bool publish_body = true;           ///< also publish the body as /garment/body_marker
  int max_bodies = 1;                 ///< body_ids served at once, each its own state (> 1: per-body mesh topics)
  /// Poses queued while one is computed: few for live input (the newest wins, older ones are dropped), many for a
  /// bag replayed faster than the node keeps up (every pose, in order). >= 1.
  int pose_queue = 16;
  double marker_max_rate_hz = 30.0;   ///< markers are for eyes: throttled (0 = every pose)
  std::vector<double> garment_rgba = {0.85, 0.3, 0.25, 1.0};
  std::vector<double> body_rgba = {0.75, 0.75, 0.78, 1.0};
};

/// The topic name segment of a body_id: "body_" and the id, its characters other than letters, digits and '_'
/// replaced by '_' (a ROS name cannot hold them).
std::string bodyTopicName(const std::string& body_id);

class GarmentNode {
 public:
  GarmentNode(ros::NodeHandle& nh, const GarmentNodeConfig& config);
  GarmentNode(const GarmentNode&) = delete;
  GarmentNode& operator=(const GarmentNode&) = delete;

 private:
  void onPose(const garment_prediction::SmplPose::ConstPtr& msg);
  /// One body's garment state and outputs.
  struct Body {
    std::unique_ptr<gp::GarmentStream> stream;
    ros::Publisher mesh_pub;
    std::string marker_ns;  ///< the node's namespace (and the body's, with several): bodies on one topic stay apart
    Throttle marker_throttle;
    long restarts_logged = 0, fallbacks_logged = 0;
    long reused_seen = 0;          ///< the stream's reused() at the last prediction
    bool markers_current = false;  ///< the last markers published show the last garment (a still body: not again)
    // Published by pointer (zero-copy to nodelets in the same manager).
    MessagePool<garment_prediction::TriangleMesh> mesh_msgs;
    MessagePool<visualization_msgs::Marker> marker_msgs, body_marker_msgs;
  };

  std::unique_ptr<gp::GarmentStream> makeStream() const;
  /// The body a pose of `body_id` is for (made on its first pose), or null with `why` set when max_bodies are taken.
  Body* bodyFor(const std::string& body_id, std::string& why);
  void process(const garment_prediction::SmplPose& msg);
  /// The garment of the body's last admitted pose into V_garment_; whether it was the last one's (a still body).
  bool predict(Body& body);
  void publishMarkers(Body& body, bool garment, bool skeleton, const std_msgs::Header& header);
  void reject(const std::string& why);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  GarmentNodeConfig config_;
  ros::NodeHandle nh_;
  std::shared_ptr<const gp::BodyModel> body_model_;
  gp::TriangleMesh garment_;
  std::shared_ptr<const gp::GcnModel> model_;
  std::map<std::string, Body> bodies_;  ///< by body_id; with max_bodies 1 one entry under ""
  long computed_ = 0;                             ///< poses whose garment was computed, since the start
  long still_ = 0;                                ///< of them, poses of a body standing still (garment reused)
  double work_ms_sum_ = 0.0, work_ms_max_ = 0.0;  ///< time in process() for poses that were computed, this window
  long work_count_ = 0;                           ///< computed poses this window
  std::vector<uint32_t> garment_triangles_;
  std_msgs::ColorRGBA garment_color_, body_color_;

  ros::Subscriber pose_sub_;
  ros::Publisher marker_pub_, body_marker_pub_;
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diagnostics_timer_;

  // Per-frame buffers, sized once.
  gp::MatrixX3fR V_garment_;
  gp::MatrixX3fR V_body_;
  gp::MatrixX3dR V_body_d_;

  RateStats stats_;
};

}  // namespace gp_ros
