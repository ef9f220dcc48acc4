#include "garment_prediction/ros/garment_node.h"

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

GarmentNode::GarmentNode(ros::NodeHandle& nh, const GarmentNodeConfig& config)
    : config_(config), marker_throttle_(config.marker_max_rate_hz) {
  auto body = std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model_path));
  const gp::TriangleMesh garment = gp::loadMesh(config_.garment_path);
  std::shared_ptr<const gp::GcnModel> model;
  if (config_.model == "gcn") model = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(config_.gcn_model_path));
  stream_ = std::make_unique<gp::GarmentStream>(body, garment, model, config_.stream, "garment " + config_.garment_path,
                                                "model " + config_.gcn_model_path);
  garment_triangles_ = flattenTriangles(stream_->mesh().F);
  garment_color_ = makeColor(config_.garment_rgba);
  body_color_ = makeColor(config_.body_rgba);

  mesh_pub_ = nh.advertise<garment_prediction::TriangleMesh>("garment/mesh", 4, true);
  marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/marker", 2, true);
  if (config_.publish_body) body_marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/body_marker", 2, true);
  pose_sub_ = nh.subscribe("smpl_pose", 16, &GarmentNode::onPose, this, ros::TransportHints().tcpNoDelay());

  diagnostics_.setHardwareID("garment_node");
  diagnostics_.add("garment", this, &GarmentNode::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
  ROS_INFO("garment_node: %s by %s (%d vertices, %zu triangles) on %s", config_.garment_path.c_str(),
           stream_->usesGcn() ? ("the GCN " + config_.gcn_model_path).c_str() : "skinning",
           static_cast<int>(stream_->mesh().V.rows()), garment_triangles_.size() / 3, config_.body_model_path.c_str());
}

void GarmentNode::onPose(const garment_prediction::SmplPose::ConstPtr& msg) {
  ++stats_.received;
  try {
    process(*msg);
  } catch (const std::exception& e) {
    reject(std::string("processing failed: ") + e.what());
  }
}

void GarmentNode::reject(const std::string& why) {
  ++stats_.rejected;
  stats_.last_rejection = why;
  ROS_WARN_THROTTLE(1.0, "garment_node: rejected pose (%ld so far): %s", stats_.rejected, why.c_str());
}

void GarmentNode::process(const garment_prediction::SmplPose& msg) {
  const ros::WallTime start = ros::WallTime::now();
  const std::string why = stream_->admit(fromMsg(msg), msg.body_id, msg.header.stamp.toSec());
  if (!why.empty()) return reject(why);

  const bool want_mesh = mesh_pub_.getNumSubscribers() > 0;
  const bool marker_due = marker_throttle_.due(start);
  const bool want_marker = marker_due && marker_pub_.getNumSubscribers() > 0;
  const bool want_body = marker_due && config_.publish_body && body_marker_pub_.getNumSubscribers() > 0;
  if (!want_mesh && !want_marker && !want_body) {
    ++stats_.skipped_no_subscriber;
    return;
  }
  std_msgs::Header header = msg.header;
  if (!config_.frame_id.empty()) header.frame_id = config_.frame_id;

  if (want_mesh || want_marker) {
    stream_->predict(V_garment_);
    if (stream_->restarts() > restarts_logged_) {
      restarts_logged_ = stream_->restarts();
      ROS_INFO_THROTTLE(1.0, "garment_node: GCN state restarted from the skinned garment: %s",
                        stream_->lastRestart().c_str());
    }
    if (stream_->fallbacks() > fallbacks_logged_) {
      fallbacks_logged_ = stream_->fallbacks();
      ROS_WARN_THROTTLE(1.0, "garment_node: GCN prediction rejected (not finite or beyond range): skinned garment "
                             "shown, state re-seeded (%ld so far)", fallbacks_logged_);
    }
  }
  if (want_mesh) {
    fillMeshMsg(V_garment_, garment_triangles_, header, mesh_msg_);
    mesh_pub_.publish(mesh_msg_);
    stats_.onPublished(msg.header.stamp);
  }
  if (want_marker || want_body) marker_throttle_.mark(start);
  if (want_marker) {
    fillTriangleMarker(V_garment_, stream_->mesh().F, header, "garment", 0, garment_color_, marker_msg_);
    marker_pub_.publish(marker_msg_);
  }
  if (want_body) {
    stream_->bodyVertices(V_body_d_);
    V_body_ = V_body_d_.cast<float>();
    fillTriangleMarker(V_body_, stream_->body().model().faces, header, "body", 0, body_color_, body_marker_msg_);
    body_marker_pub_.publish(body_marker_msg_);
  }
  const double ms = (ros::WallTime::now() - start).toSec() * 1000.0;
  work_ms_sum_ += ms;
  work_ms_max_ = std::max(work_ms_max_, ms);
  ++work_count_;
  ++computed_;
}

void GarmentNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  if (stats_.rejected > 0 && !stats_.last_rejection.empty()) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "rejected poses: " + stats_.last_rejection);
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
  // Counts since the start: received = rejected + skipped + computed. Rate, latency and work: since the last report.
  status.add("poses received", stats_.received);
  status.add("poses rejected", stats_.rejected);
  status.add("meshes published", stats_.published);
  status.add("poses skipped (no subscriber)", stats_.skipped_no_subscriber);
  status.add("poses computed", computed_);
  status.add("mesh rate [Hz]", stats_.rateHz());
  status.add("mean latency [ms]", stats_.meanLatencyMs());
  status.add("max latency [ms]", stats_.maxLatencyMs());
  status.add("mean work per pose [ms]", work_count_ ? work_ms_sum_ / work_count_ : 0.0);
  status.add("max work per pose [ms]", work_ms_max_);
  status.add("model", config_.model);
  status.add("body reshapes", stream_->reshapes());
  if (stream_->usesGcn()) {
    status.add("GCN state restarts", stream_->restarts());
    status.add("GCN fallbacks to skinning", stream_->fallbacks());
    status.add("last restart", stream_->lastRestart());
  }
  stats_.reset();
  work_ms_sum_ = work_ms_max_ = 0.0;
  work_count_ = 0;
}

}  // namespace gp_ros
