#include "garment_prediction/ros/ros_params.h"

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/util/error.h"

namespace gp_ros {

namespace {
template <typename T>
void get(const ros::NodeHandle& pnh, const std::string& name, T& value) {
  if (!pnh.hasParam(name)) return;
  if (!pnh.getParam(name, value)) {
    throw gp::InputError("parameter " + pnh.resolveName(name) + " has the wrong type");
  }
}

void getPositive(const ros::NodeHandle& pnh, const std::string& name, double& value, bool allow_zero) {
  get(pnh, name, value);
  if (!(value > 0 || (allow_zero && value == 0))) {
    throw gp::InputError("parameter " + pnh.resolveName(name) + " = " + std::to_string(value) + " must be " +
                         (allow_zero ? "non-negative" : "positive"));
  }
}

void getGate(const ros::NodeHandle& pnh, gp::PoseGateConfig& gate) {
  get(pnh, "body_id", gate.body_id);
  getPositive(pnh, "limits/max_joint_angle_rad", gate.limits.max_joint_angle_rad, false);
  getPositive(pnh, "limits/max_abs_beta", gate.limits.max_abs_beta, false);
  getPositive(pnh, "limits/max_abs_trans_m", gate.limits.max_abs_trans_m, false);
  get(pnh, "restart_after_backward", gate.restart_after_backward);
  if (gate.restart_after_backward < 1) {
    throw gp::InputError("parameter " + pnh.resolveName("restart_after_backward") + " must be at least 1");
  }
}

void requireNonEmpty(const ros::NodeHandle& pnh, const std::string& name, const std::string& value) {
  if (value.empty()) throw gp::InputError("parameter " + pnh.resolveName(name) + " is required");
}
}  // namespace

GarmentNodeConfig garmentNodeConfigFromParams(const ros::NodeHandle& pnh) {
  GarmentNodeConfig c;
  get(pnh, "model", c.model);
  if (c.model != "skinning" && c.model != "gcn") {
    throw gp::InputError("parameter " + pnh.resolveName("model") + " = '" + c.model +
                         "' is not an available garment model (available: gcn, skinning)");
  }
  if (c.model == "gcn") {
    get(pnh, "gcn_model", c.gcn_model_path);
    requireNonEmpty(pnh, "gcn_model", c.gcn_model_path);
  }
  get(pnh, "threads", c.stream.threads);
  if (c.stream.threads < 1) throw gp::InputError("parameter " + pnh.resolveName("threads") + " must be at least 1");
  getPositive(pnh, "max_gap_s", c.stream.max_gap_s, false);
  getPositive(pnh, "max_root_jump_m", c.stream.max_root_jump_m, false);
  getPositive(pnh, "betas_tolerance", c.stream.betas_tolerance, true);
  get(pnh, "body_clearance_m", c.stream.body_clearance_m);
  get(pnh, "body_model", c.body_model_path);
  get(pnh, "garment", c.garment_path);
  requireNonEmpty(pnh, "body_model", c.body_model_path);
  requireNonEmpty(pnh, "garment", c.garment_path);
  get(pnh, "frame_id", c.frame_id);
  get(pnh, "publish_body", c.publish_body);
  get(pnh, "max_bodies", c.max_bodies);
  get(pnh, "pose_queue", c.pose_queue);
  if (c.pose_queue < 1) throw gp::InputError("parameter " + pnh.resolveName("pose_queue") + " must be at least 1");
  if (c.max_bodies < 1) throw gp::InputError("parameter " + pnh.resolveName("max_bodies") + " must be at least 1");
  getPositive(pnh, "marker_max_rate_hz", c.marker_max_rate_hz, true);
  get(pnh, "garment_rgba", c.garment_rgba);
  get(pnh, "body_rgba", c.body_rgba);
  getGate(pnh, c.stream.gate);
  return c;
}

ClothSimNodeConfig clothSimNodeConfigFromParams(const ros::NodeHandle& pnh) {
  ClothSimNodeConfig c;
  get(pnh, "scene", c.scene_path);
  get(pnh, "package_dir", c.package_dir);
  requireNonEmpty(pnh, "scene", c.scene_path);
  requireNonEmpty(pnh, "package_dir", c.package_dir);
  get(pnh, "method", c.method);
  if (!c.method.empty()) gp::parseSolverMethod(c.method);  // names the word it refuses
  get(pnh, "substeps", c.substeps);
  get(pnh, "stretch_iterations", c.stretch_iterations);
  get(pnh, "resolution", c.resolution);
  if (c.substeps < 0 || c.stretch_iterations < 0 || c.resolution < 0) {
    throw gp::InputError("parameters substeps, stretch_iterations and resolution must be >= 0");
  }
  get(pnh, "drive_from_topic", c.drive_from_topic);
  get(pnh, "garment", c.garment);
  getPositive(pnh, "max_lag_s", c.max_lag_s, false);
  get(pnh, "frame_id", c.frame_id);
  getPositive(pnh, "marker_max_rate_hz", c.marker_max_rate_hz, true);
  get(pnh, "cloth_rgba", c.cloth_rgba);
  get(pnh, "body_rgba", c.body_rgba);
  getGate(pnh, c.gate);
  return c;
}

ClothSrNodeConfig clothSrNodeConfigFromParams(const ros::NodeHandle& pnh) {
  ClothSrNodeConfig c;
  get(pnh, "model", c.model_path);
  requireNonEmpty(pnh, "model", c.model_path);
  get(pnh, "threads", c.predictor.threads);
  if (c.predictor.threads < 1) throw gp::InputError("parameter threads must be >= 1");
  getPositive(pnh, "max_gap_s", c.predictor.max_gap_s, false);
  get(pnh, "smoothing_iterations", c.predictor.smoothing.iterations);
  if (c.predictor.smoothing.iterations < 0) throw gp::InputError("parameter smoothing_iterations must be >= 0");
  getPositive(pnh, "smoothing_sigma_m", c.predictor.smoothing.range_sigma_m, false);
  getPositive(pnh, "marker_max_rate_hz", c.marker_max_rate_hz, true);
  get(pnh, "cloth_rgba", c.cloth_rgba);
  get(pnh, "display_offset_m", c.display_offset_m);
  if (c.display_offset_m.size() != 3) throw gp::InputError("parameter display_offset_m must have 3 values");
  return c;
}

PosePublisherConfig posePublisherConfigFromParams(const ros::NodeHandle& pnh) {
  PosePublisherConfig c;
  get(pnh, "motion", c.motion);
  get(pnh, "body_model", c.body_model_path);
  get(pnh, "joint_map", c.source.joint_map_path);
  requireNonEmpty(pnh, "motion", c.motion);
  requireNonEmpty(pnh, "body_model", c.body_model_path);
  getPositive(pnh, "rate_hz", c.rate_hz, true);
  getPositive(pnh, "speed", c.speed, false);
  get(pnh, "loop", c.loop);
  get(pnh, "frame_id", c.frame_id);
  get(pnh, "body_id", c.body_id);
  std::vector<double> offset(c.offset_m.begin(), c.offset_m.end());
  get(pnh, "offset_m", offset);
  if (offset.size() != 3 || !std::all_of(offset.begin(), offset.end(), [](double v) { return std::isfinite(v); })) {
    throw gp::InputError("parameter " + pnh.resolveName("offset_m") + " must be 3 finite numbers [m]");
  }
  std::copy(offset.begin(), offset.end(), c.offset_m.begin());
  get(pnh, "start_at_origin", c.start_at_origin);
  get(pnh, "publish_tf", c.publish_tf);
  get(pnh, "tf_prefix", c.tf_prefix);
  getPositive(pnh, "start_delay_s", c.start_delay_s, true);
  getPositive(pnh, "procedural/fps", c.source.procedural.fps, false);
  getPositive(pnh, "procedural/duration_s", c.source.procedural.duration_s, false);
  getPositive(pnh, "procedural/cycle_s", c.source.procedural.cycle_s, false);
  get(pnh, "procedural/intensity", c.source.procedural.intensity);
  int seed = static_cast<int>(c.source.procedural.seed);
  get(pnh, "procedural/seed", seed);
  c.source.procedural.seed = static_cast<unsigned>(seed);
  return c;
}

TfPoseSourceConfig tfPoseSourceConfigFromParams(const ros::NodeHandle& pnh) {
  TfPoseSourceConfig c;
  get(pnh, "joint_map", c.joint_map_path);
  get(pnh, "body_model", c.body_model_path);
  requireNonEmpty(pnh, "joint_map", c.joint_map_path);
  requireNonEmpty(pnh, "body_model", c.body_model_path);
  get(pnh, "frame_prefix", c.frame_prefix);
  get(pnh, "world_frame", c.world_frame);
  requireNonEmpty(pnh, "world_frame", c.world_frame);
  get(pnh, "up_axis", c.up_axis);
  get(pnh, "rest_pose", c.rest_pose);
  try {
    gp::parseRestPoseSource(c.rest_pose);
  } catch (const gp::InputError& e) {
    throw gp::InputError("parameter " + pnh.resolveName("rest_pose") + ": " + e.what());
  }
  getPositive(pnh, "rate_hz", c.rate_hz, false);
  get(pnh, "frame_id", c.frame_id);
  get(pnh, "body_id", c.body_id);
  return c;
}

MeshMonitorConfig meshMonitorConfigFromParams(const ros::NodeHandle& pnh) {
  MeshMonitorConfig c;
  get(pnh, "mesh_topic", c.mesh_topic);
  get(pnh, "pose_topic", c.pose_topic);
  getPositive(pnh, "warmup_s", c.warmup_s, true);
  getPositive(pnh, "duration_s", c.duration_s, false);
  get(pnh, "summary_file", c.summary_file);
  get(pnh, "diagnostics_name", c.diagnostics_name);
  get(pnh, "shutdown_when_done", c.shutdown_when_done);
  get(pnh, "checksum_file", c.checksum_file);
  return c;
}

SequencePlayerConfig sequencePlayerConfigFromParams(const ros::NodeHandle& pnh) {
  SequencePlayerConfig c;
  get(pnh, "file", c.file);
  requireNonEmpty(pnh, "file", c.file);
  get(pnh, "frame_id", c.frame_id);
  getPositive(pnh, "speed", c.speed, false);
  get(pnh, "hold_frame", c.hold_frame);
  if (c.hold_frame < -1) throw gp::InputError("parameter hold_frame must be -1 (play) or a frame index");
  get(pnh, "low_rgba", c.low_rgba);
  get(pnh, "medium_rgba", c.medium_rgba);
  get(pnh, "high_rgba", c.high_rgba);
  get(pnh, "cloth_rgba", c.cloth_rgba);
  get(pnh, "body_model", c.body_model);
  get(pnh, "body_rgba", c.body_rgba);
  return c;
}

}  // namespace gp_ros
