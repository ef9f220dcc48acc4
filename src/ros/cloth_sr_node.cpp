#include "garment_prediction/ros/cloth_sr_node.h"

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

ClothSrNode::ClothSrNode(ros::NodeHandle& nh, const ClothSrNodeConfig& config)
    : config_(config), marker_throttle_(config.marker_max_rate_hz) {
  if (config_.display_offset_m.size() != 3) throw gp::InputError("parameter display_offset_m must have 3 values");
  predictor_ = std::make_unique<gp::SrPredictor>(gp::SrModel::load(config_.model_path), config_.predictor);
  triangles_ = flattenTriangles(predictor_->fineFaces());
  color_ = makeColor(config_.cloth_rgba);
  mesh_pub_ = nh.advertise<garment_prediction::TriangleMesh>("cloth/mesh", 30, true);
  marker_pub_ = nh.advertise<visualization_msgs::Marker>("cloth/marker", 2, true);
  // Two seconds of a 30 Hz stream: a loaded machine delays fine meshes rather than dropping coarse frames, which
  // would leave holes in the window.
  sub_ = nh.subscribe("cloth/lowres_mesh", 60, &ClothSrNode::onMesh, this, ros::TransportHints().tcpNoDelay());
  diagnostics_.setHardwareID("cloth_sr_node");
  diagnostics_.add("super-resolution", this, &ClothSrNode::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
  const gp::SrModel& m = predictor_->model();
  ROS_INFO("cloth_sr_node: %s, %d x %d -> %d x %d, %d frames (%s), trained on %s coarse runs at %s substeps",
           config_.model_path.c_str(), m.coarseSide(), m.coarseSide(), m.fineSide(), m.fineSide(), m.config().frames,
           m.config().causal ? "causal: the newest frame" : "the centre frame", m.notes.count("scene") ? m.notes.at("scene").c_str() : "?",
           m.notes.count("coarse_substeps") ? m.notes.at("coarse_substeps").c_str() : "?");
}

void ClothSrNode::onMesh(const garment_prediction::TriangleMesh::ConstPtr& msg) {
  ++stats_.received;
  try {
    const ros::WallTime t0 = ros::WallTime::now();
    std::string why = meshFromMsg(*msg, V_, F_);
    if (!why.empty()) {
      ++stats_.rejected;
      stats_.last_rejection = why;
      ROS_WARN_THROTTLE(1.0, "cloth_sr_node: rejected coarse mesh (%ld so far): %s", stats_.rejected, why.c_str());
      return;
    }
    const bool wanted = mesh_pub_.getNumSubscribers() > 0 || marker_pub_.getNumSubscribers() > 0;
    const auto outcome = predictor_->push(V_, F_, static_cast<int64_t>(msg->header.stamp.toNSec()), &why, wanted);
    switch (outcome) {
      case gp::SrPredictor::Outcome::kRejected:
        ++stats_.rejected;
        stats_.last_rejection = why;
        ROS_WARN_THROTTLE(1.0, "cloth_sr_node: rejected coarse mesh (%ld so far), last good mesh kept: %s", stats_.rejected,
                          why.c_str());
        return;
      case gp::SrPredictor::Outcome::kRestarted:
        ++restarts_;
        last_restart_ = why;
        ROS_WARN_THROTTLE(1.0, "cloth_sr_node: window restarted (%ld so far), last good mesh kept: %s", restarts_, why.c_str());
        break;
      default:
        break;
    }
    frame_id_ = msg->header.frame_id;
    if (outcome == gp::SrPredictor::Outcome::kFilling || outcome == gp::SrPredictor::Outcome::kRestarted) return;
    if (outcome == gp::SrPredictor::Outcome::kWindowed) {
      ++stats_.skipped_no_subscriber;
      return;
    }
    std_msgs::Header header;
    header.stamp.fromNSec(static_cast<uint64_t>(predictor_->fineStampNs()));
    header.frame_id = frame_id_;
    if (mesh_pub_.getNumSubscribers() > 0) {
      fillMeshMsg(predictor_->fineVertices(), triangles_, header, mesh_msg_);
      mesh_pub_.publish(mesh_msg_);
    }
    stats_.onPublished(header.stamp);
    const ros::WallTime now = ros::WallTime::now();
    if (marker_pub_.getNumSubscribers() > 0 && marker_throttle_.due(now)) {
      marker_throttle_.mark(now);
      fillTriangleMarker(predictor_->fineVertices(), predictor_->fineFaces(), header, "cloth_sr", 0, color_, marker_msg_);
      marker_msg_.pose.position.x = config_.display_offset_m[0];
      marker_msg_.pose.position.y = config_.display_offset_m[1];
      marker_msg_.pose.position.z = config_.display_offset_m[2];
      marker_pub_.publish(marker_msg_);
    }
    const double ms = (ros::WallTime::now() - t0).toSec() * 1000.0;
    work_ms_sum_ += ms;
    work_ms_max_ = std::max(work_ms_max_, ms);
    ++work_n_;
  } catch (const std::exception& e) {
    ++stats_.rejected;
    stats_.last_rejection = e.what();
    ROS_ERROR_THROTTLE(1.0, "cloth_sr_node: prediction failed, last good mesh kept: %s", e.what());
  }
}

void ClothSrNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  if (stats_.received == 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no coarse mesh received on /cloth/lowres_mesh");
  } else if (stats_.rejected > 0 || restarts_ > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                   "rejected: " + stats_.last_rejection + (restarts_ ? "; restarted: " + last_restart_ : ""));
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "streaming");
  }
  const gp::SrTimings& t = predictor_->timings();
  status.add("coarse meshes received", stats_.received);
  status.add("coarse meshes rejected", stats_.rejected);
  status.add("window restarts", restarts_);
  status.add("skipped (no subscriber)", stats_.skipped_no_subscriber);
  status.add("fine meshes published", stats_.published);
  status.add("fine mesh rate [Hz]", stats_.rateHz());
  status.add("latency mean [ms]", stats_.meanLatencyMs());
  status.add("latency max [ms]", stats_.maxLatencyMs());
  status.add("work per frame mean [ms]", work_n_ ? work_ms_sum_ / work_n_ : 0.0);
  status.add("work per frame max [ms]", work_ms_max_);
  status.add("last sampling [ms]", t.sampling_ms);
  status.add("last prediction [ms]", t.prediction_ms);
  status.add("last reconstruction [ms]", t.reconstruction_ms);
  stats_.reset();
  work_ms_sum_ = work_ms_max_ = 0.0;
  work_n_ = 0;
}

}  // namespace gp_ros
