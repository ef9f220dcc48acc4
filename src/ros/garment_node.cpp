#include "garment_prediction/ros/garment_node.h"

#include <cctype>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

std::string bodyTopicName(const std::string& body_id) {
  std::string name = "body_" + body_id;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
  }
  return name;
}

GarmentNode::GarmentNode(ros::NodeHandle& nh, const GarmentNodeConfig& config) : config_(config), nh_(nh) {
  if (config_.max_bodies < 1) throw gp::InputError("max_bodies must be at least 1");
  if (config_.pose_queue < 1) throw gp::InputError("pose_queue must be at least 1");
  body_model_ = std::make_shared<const gp::BodyModel>(gp::loadBodyModel(config_.body_model_path));
  garment_ = gp::loadMesh(config_.garment_path);
  if (config_.model == "gcn") model_ = std::make_shared<const gp::GcnModel>(gp::loadGcnModel(config_.gcn_model_path));
  // The single body's state now; with several, each body's on its first pose, and one here that checks the model
  // fits the garment before any pose comes.
  std::string why;
  std::unique_ptr<gp::GarmentStream> probe;
  if (config_.max_bodies > 1) probe = makeStream();
  const gp::GarmentStream& first = probe ? *probe : *bodyFor("", why)->stream;
  garment_triangles_ = flattenTriangles(first.mesh().F);
  garment_color_ = makeColor(config_.garment_rgba);
  body_color_ = makeColor(config_.body_rgba);
  const int vertices = static_cast<int>(first.mesh().V.rows());
  const bool gcn = first.usesGcn();

  marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/marker", 2 * config_.max_bodies, true);
  if (config_.publish_body) {
    body_marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/body_marker", 2 * config_.max_bodies, true);
  }
  pose_sub_ = nh.subscribe("smpl_pose", config_.pose_queue, &GarmentNode::onPose, this,
                           ros::TransportHints().tcpNoDelay());

  diagnostics_.setHardwareID("garment_node");
  // Named by the namespace too: the garment nodelets of one manager (crowd.launch) report apart.
  diagnostics_.add(nh.getNamespace() == "/" ? "garment" : nh.getNamespace() + " garment", this, &GarmentNode::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
  ROS_INFO("garment_node: %s by %s (%d vertices, %zu triangles) on %s, up to %d bodies", config_.garment_path.c_str(),
           gcn ? ("the GCN " + config_.gcn_model_path).c_str() : "skinning", vertices, garment_triangles_.size() / 3,
           config_.body_model_path.c_str(), config_.max_bodies);
}

std::unique_ptr<gp::GarmentStream> GarmentNode::makeStream() const {
  return std::make_unique<gp::GarmentStream>(body_model_, garment_, model_, config_.stream,
                                             "garment " + config_.garment_path, "model " + config_.gcn_model_path);
}

GarmentNode::Body* GarmentNode::bodyFor(const std::string& body_id, std::string& why) {
  const std::string key = config_.max_bodies > 1 ? body_id : "";
  const auto found = bodies_.find(key);
  if (found != bodies_.end()) return &found->second;
  if (static_cast<int>(bodies_.size()) >= config_.max_bodies) {
    why = "body_id '" + body_id + "' would be body " + std::to_string(bodies_.size() + 1) + " of max_bodies " +
          std::to_string(config_.max_bodies);
    return nullptr;
  }
  Body& body = bodies_[key];
  body.stream = makeStream();
  const std::string ns = nh_.getNamespace() == "/" ? "" : nh_.getNamespace() + "/";
  const std::string topic = config_.max_bodies > 1 ? "garment/" + bodyTopicName(body_id) + "/mesh" : "garment/mesh";
  body.mesh_pub = nh_.advertise<garment_prediction::TriangleMesh>(topic, 4, true);
  body.marker_ns = config_.max_bodies > 1 ? ns + bodyTopicName(body_id) + "/" : ns;
  body.marker_throttle = Throttle(config_.marker_max_rate_hz);
  return &body;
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
  std::string why;
  Body* body = bodyFor(msg.body_id, why);
  if (!body) return reject(why);
  why = body->stream->admit(fromMsg(msg), msg.body_id, msg.header.stamp.toSec());
  if (!why.empty()) return reject(why);

  const bool want_mesh = body->mesh_pub.getNumSubscribers() > 0;
  const bool marker_due = body->marker_throttle.due(start);
  const bool want_marker = marker_due && marker_pub_.getNumSubscribers() > 0;
  const bool want_body = marker_due && config_.publish_body && body_marker_pub_.getNumSubscribers() > 0;
  if (!want_mesh && !want_marker && !want_body) {
    ++stats_.skipped_no_subscriber;
    return;
  }
  std_msgs::Header header = msg.header;
  if (!config_.frame_id.empty()) header.frame_id = config_.frame_id;

  // A body standing still gets its last garment again: the mesh goes out with the new stamp, the markers already
  // show it.
  const bool still = (want_mesh || want_marker) && predict(*body);
  if (want_mesh) {
    const auto mesh = body->mesh_msgs.next();
    fillMeshMsg(V_garment_, garment_triangles_, header, *mesh);
    body->mesh_pub.publish(mesh);
    stats_.onPublished(msg.header.stamp);
  }
  if ((want_marker || want_body) && !(still && body->markers_current)) {
    body->marker_throttle.mark(start);
    publishMarkers(*body, want_marker, want_body, header);
    body->markers_current = want_marker && (want_body || !config_.publish_body);
  }
  still_ += still ? 1 : 0;
  const double ms = (ros::WallTime::now() - start).toSec() * 1000.0;
  work_ms_sum_ += ms;
  work_ms_max_ = std::max(work_ms_max_, ms);
  ++work_count_;
  ++computed_;
}

bool GarmentNode::predict(Body& body) {
  gp::GarmentStream& stream = *body.stream;
  stream.predict(V_garment_);
  const bool still = stream.reused() > body.reused_seen;
  body.reused_seen = stream.reused();
  if (!still) body.markers_current = false;
  if (stream.restarts() > body.restarts_logged) {
    body.restarts_logged = stream.restarts();
    ROS_INFO_THROTTLE(1.0, "garment_node: GCN state restarted from the skinned garment: %s",
                      stream.lastRestart().c_str());
  }
  if (stream.fallbacks() > body.fallbacks_logged) {
    body.fallbacks_logged = stream.fallbacks();
    ROS_WARN_THROTTLE(1.0, "garment_node: GCN prediction rejected (not finite or beyond range): skinned garment "
                           "shown, state re-seeded (%ld so far)", body.fallbacks_logged);
  }
  return still;
}

void GarmentNode::publishMarkers(Body& body, bool garment, bool skeleton, const std_msgs::Header& header) {
  if (garment) {
    const auto marker = body.marker_msgs.next();
    fillTriangleMarker(V_garment_, body.stream->mesh().F, header, body.marker_ns + "garment", 0, garment_color_,
                       *marker);
    marker_pub_.publish(marker);
  }
  if (skeleton) {
    body.stream->bodyVertices(V_body_d_);
    V_body_ = V_body_d_.cast<float>();
    const auto marker = body.body_marker_msgs.next();
    fillTriangleMarker(V_body_, body.stream->body().model().faces, header, body.marker_ns + "body", 0, body_color_,
                       *marker);
    body_marker_pub_.publish(marker);
  }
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
  status.add("poses of a still body (garment reused)", still_);
  status.add("mesh rate [Hz]", stats_.rateHz());
  status.add("mean latency [ms]", stats_.meanLatencyMs());
  status.add("max latency [ms]", stats_.maxLatencyMs());
  status.add("mean work per pose [ms]", work_count_ ? work_ms_sum_ / work_count_ : 0.0);
  status.add("max work per pose [ms]", work_ms_max_);
  status.add("model", config_.model);
  status.add("bodies", bodies_.size());
  long reshapes = 0, restarts = 0, fallbacks = 0;
  std::string last_restart;
  for (const auto& [id, body] : bodies_) {
    reshapes += body.stream->reshapes();
    restarts += body.stream->restarts();
    fallbacks += body.stream->fallbacks();
    if (!body.stream->lastRestart().empty()) last_restart = body.stream->lastRestart();
  }
  status.add("body reshapes", reshapes);
  if (model_) {
    status.add("GCN state restarts", restarts);
    status.add("GCN fallbacks to skinning", fallbacks);
    status.add("last restart", last_restart);
  }
  stats_.reset();
  work_ms_sum_ = work_ms_max_ = 0.0;
  work_count_ = 0;
}

}  // namespace gp_ros
