#include "garment_prediction/ros/cloth_sim_node.h"

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/ros/msg_conversion.h"

namespace gp_ros {

ClothSimNode::ClothSimNode(ros::NodeHandle& nh, const ClothSimNodeConfig& config)
    : config_(config), gate_(config.gate), marker_throttle_(config.marker_max_rate_hz) {
  gp::SceneConfig scene = gp::loadScene(config_.scene_path, config_.package_dir);
  if (!config_.method.empty()) scene.solver.method = gp::parseSolverMethod(config_.method);
  if (config_.substeps > 0) scene.solver.substeps = config_.substeps;
  if (config_.stretch_iterations > 0) scene.solver.stretch_iterations = config_.stretch_iterations;
  if (config_.resolution > 0) scene.grid_x = scene.grid_y = config_.resolution;
  if (!config_.garment.empty()) {
    scene.garment_path = config_.garment.front() == '/' ? config_.garment : config_.package_dir + "/" + config_.garment;
  }
  gp::PosePlaybackConfig playback;
  playback.frame_dt_s = scene.solver.frame_dt_s;
  playback.max_lag_s = config_.max_lag_s;
  playback_ = std::make_unique<gp::PosePlayback>(playback);
  scene_ = std::make_unique<gp::ClothScene>(scene);
  garment_ = scene.kind == gp::SceneKind::kGarment;
  triangles_ = flattenTriangles(scene_->solver().faces());
  cloth_color_ = makeColor(config_.cloth_rgba);
  body_color_ = makeColor(config_.body_rgba);
  const std::string ns = garment_ ? "garment/" : "cloth/";
  // A second of frames per subscriber: a subscriber that falls behind for a moment (cloth_sr_node on a loaded
  // machine) gets every frame late rather than a window with holes.
  mesh_pub_ = nh.advertise<garment_prediction::TriangleMesh>(ns + (garment_ ? "mesh" : "lowres_mesh"), 30, true);
  marker_pub_ = nh.advertise<visualization_msgs::Marker>(ns + (garment_ ? "marker" : "lowres_marker"), 2, true);
  if (garment_) body_marker_pub_ = nh.advertise<visualization_msgs::Marker>("garment/body_marker", 2, true);
  if (garment_ && config_.drive_from_topic) {
    pose_sub_ = nh.subscribe("smpl_pose", 16, &ClothSimNode::onPose, this, ros::TransportHints().tcpNoDelay());
  }
  diagnostics_.setHardwareID("cloth_sim_node");
  diagnostics_.add("cloth", this, &ClothSimNode::diagnose);
  diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.update(); });
  timer_ = nh.createSteadyTimer(ros::WallDuration(scene.solver.frame_dt_s), &ClothSimNode::onTick, this);
  ROS_INFO("cloth_sim_node: scene %s, %d vertices, %.1f Hz, %d substeps%s", scene.name.c_str(),
           static_cast<int>(scene_->solver().positions().rows()), 1.0 / scene.solver.frame_dt_s,
           scene.solver.substeps, config_.drive_from_topic ? ", driven by /smpl_pose" : "");
}

void ClothSimNode::onPose(const garment_prediction::SmplPose::ConstPtr& msg) {
  ++stats_.received;
  const gp::SmplPose pose = fromMsg(*msg);
  const std::string why = gate_.admit(pose, msg->body_id, msg->header.stamp.toSec());
  if (!why.empty()) {
    ++stats_.rejected;
    stats_.last_rejection = why;
    ROS_WARN_THROTTLE(1.0, "cloth_sim_node: rejected pose (%ld so far): %s", stats_.rejected, why.c_str());
    return;
  }
  playback_->push(pose, msg->header.stamp.toNSec(), gate_.restarted());
}

void ClothSimNode::onTick(const ros::SteadyTimerEvent&) {
  try {
    const ros::WallTime t0 = ros::WallTime::now();
    if (garment_ && config_.drive_from_topic) {
      const std::optional<gp::PlaybackPose> next = playback_->next();
      if (!next) return;  // wait for the first pose
      scene_->drivePose(next->pose, next->restart);
      pose_stamp_.fromNSec(next->stamp_ns);
    }
    scene_->step();
    const double ms = (ros::WallTime::now() - t0).toSec() * 1000.0;
    step_ms_sum_ += ms;
    step_ms_max_ = std::max(step_ms_max_, ms);
    ++steps_;
    if (!scene_->solver().positions().allFinite()) throw gp::InputError("the simulation produced non-finite positions");
    publish(garment_ && config_.drive_from_topic ? pose_stamp_ : ros::Time::now());
  } catch (const std::exception& e) {
    ROS_ERROR_THROTTLE(1.0, "cloth_sim_node: step failed, last good output kept: %s", e.what());
  }
}

void ClothSimNode::publish(const ros::Time& stamp) {
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = config_.frame_id;
  const bool want_mesh = mesh_pub_.getNumSubscribers() > 0;
  const ros::WallTime now = ros::WallTime::now();
  const bool marker_due = marker_throttle_.due(now);
  const bool want_marker = marker_due && marker_pub_.getNumSubscribers() > 0;
  const bool want_body = marker_due && garment_ && body_marker_pub_.getNumSubscribers() > 0;
  if (!want_mesh && !want_marker && !want_body) return;
  V_ = scene_->solver().positions().cast<float>();
  if (want_mesh) {
    fillMeshMsg(V_, triangles_, header, mesh_msg_);
    mesh_pub_.publish(mesh_msg_);
    stats_.onPublished(stamp);
  }
  if (want_marker || want_body) marker_throttle_.mark(now);
  if (want_marker) {
    fillTriangleMarker(V_, scene_->solver().faces(), header, garment_ ? "garment" : "cloth", 0, cloth_color_, marker_msg_);
    marker_pub_.publish(marker_msg_);
  }
  if (want_body) {
    const gp::SmplBody& body = *scene_->body();
    const gp::SmplPose& pose = *scene_->bodyPose();
    body.posedVertices(pose, body.skeleton(pose), V_body_);
    V_body_f_ = V_body_.cast<float>();
    fillTriangleMarker(V_body_f_, body.model().faces, header, "body", 0, body_color_, body_marker_msg_);
    body_marker_pub_.publish(body_marker_msg_);
  }
}

void ClothSimNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const double mean_ms = steps_ ? step_ms_sum_ / steps_ : 0.0;
  const double budget_ms = 1000.0 * scene_->config().solver.frame_dt_s;
  if (mean_ms > budget_ms) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "slower than real time");
  } else if (stats_.rejected > 0) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "rejected poses: " + stats_.last_rejection);
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "ok");
  }
  status.add("frames simulated", scene_->frame());
  status.add("mean step [ms]", mean_ms);
  status.add("max step [ms]", step_ms_max_);
  status.add("frame budget [ms]", budget_ms);
  status.add("max edge strain", scene_->solver().lastStats().max_stretch);
  status.add("max penetration [m]", scene_->solver().lastStats().max_penetration_m);
  status.add("vertices pinched between body parts", scene_->solver().lastStats().num_pinched);
  status.add("vertices held (last step)", scene_->solver().lastStats().num_held);
  status.add("vertices > 2 mm inside, neither held nor pinched", scene_->solver().lastStats().num_deep_unheld);
  status.add("poses received", stats_.received);
  status.add("poses rejected", stats_.rejected);
  status.add("lag behind the newest pose [s]", playback_->lagS());
  status.add("restarts after falling behind", playback_->fellBehind());
  status.add("meshes published", stats_.published);
  status.add("mesh rate [Hz]", stats_.rateHz());
  stats_.reset();
  step_ms_sum_ = step_ms_max_ = 0.0;
  steps_ = 0;
}

}  // namespace gp_ros
