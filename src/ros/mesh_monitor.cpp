#include "garment_prediction/ros/mesh_monitor.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace gp_ros {

MeshMonitor::MeshMonitor(ros::NodeHandle& nh, const MeshMonitorConfig& config) : config_(config) {
  start_ = ros::WallTime::now();
  window_begin_ = start_ + ros::WallDuration(config_.warmup_s);
  window_end_ = window_begin_ + ros::WallDuration(config_.duration_s);
  pose_sub_ = nh.subscribe(config_.pose_topic, 1000, &MeshMonitor::onPose, this, ros::TransportHints().tcpNoDelay());
  mesh_sub_ = nh.subscribe(config_.mesh_topic, 1000, &MeshMonitor::onMesh, this, ros::TransportHints().tcpNoDelay());
  diagnostics_sub_ = nh.subscribe("/diagnostics", 10, &MeshMonitor::onDiagnostics, this);
  done_timer_ = nh.createWallTimer(ros::WallDuration(config_.warmup_s + config_.duration_s + 0.5),
                                   [this](const ros::WallTimerEvent&) { finish(); }, true);
}

bool MeshMonitor::measuring(const ros::WallTime& now) const { return now >= window_begin_ && now < window_end_; }

void MeshMonitor::onPose(const garment_prediction::SmplPose::ConstPtr& msg) {
  if (!measuring(ros::WallTime::now())) return;
  ++poses_;
  // The garment node may answer before the same pose reaches this node: match a mesh that came first.
  if (early_meshes_.erase(msg->header.stamp) == 0) pending_poses_.insert(msg->header.stamp);
}

namespace {
/// FNV-1a over the vertices' bytes: equal meshes, equal sums; a changed coordinate changes it.
uint64_t verticesChecksum(const garment_prediction::TriangleMesh& msg) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& v : msg.vertices) {
    for (const float x : {v.x, v.y, v.z}) {
      unsigned char bytes[sizeof(float)];
      std::memcpy(bytes, &x, sizeof(float));
      for (const unsigned char b : bytes) h = (h ^ b) * 1099511628211ull;
    }
  }
  return h;
}
}  // namespace

void MeshMonitor::onMesh(const garment_prediction::TriangleMesh::ConstPtr& msg) {
  const ros::WallTime now = ros::WallTime::now();
  if (!config_.checksum_file.empty()) checksums_.emplace_back(msg->header.stamp, verticesChecksum(*msg));
  if (!measuring(now)) {
    pending_poses_.erase(msg->header.stamp);  // a mesh of a window pose arriving just after the window
    return;
  }
  if (meshes_ == 0) first_mesh_ = now;
  last_mesh_ = now;
  ++meshes_;
  vertices_ = msg->vertices.size();
  triangles_ = msg->triangles.size() / 3;
  frame_id_ = msg->header.frame_id;
  if (pending_poses_.erase(msg->header.stamp) == 0) early_meshes_.insert(msg->header.stamp);
  const double latency_ms = (ros::Time::now() - msg->header.stamp).toSec() * 1000.0;
  latency_sum_ms_ += latency_ms;
  latency_max_ms_ = std::max(latency_max_ms_, latency_ms);
  latencies_ms_.push_back(latency_ms);
}

void MeshMonitor::onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
  for (const auto& status : msg->status) {
    if (status.name == config_.diagnostics_name) producer_diagnostics_ = status.values;
  }
}

void MeshMonitor::finish() {
  const double span = (last_mesh_ - first_mesh_).toSec();
  const double rate = meshes_ > 1 && span > 0 ? (meshes_ - 1) / span : 0.0;
  std::vector<double> sorted = latencies_ms_;
  std::sort(sorted.begin(), sorted.end());
  const double p99 = sorted.empty() ? 0.0 : sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
  std::ostringstream s;
  s << "topic: " << config_.mesh_topic << "\n"
    << "window_s: " << config_.duration_s << "\n"
    << "poses_received: " << poses_ << "\n"
    << "meshes_received: " << meshes_ << "\n"
    << "mesh_rate_hz: " << rate << "\n"
    << "mean_latency_ms: " << (meshes_ ? latency_sum_ms_ / meshes_ : 0.0) << "\n"
    << "p99_latency_ms: " << p99 << "\n"
    << "max_latency_ms: " << latency_max_ms_ << "\n"
    << "poses_without_mesh: " << pending_poses_.size() << "\n"
    << "meshes_without_pose_in_window: " << early_meshes_.size() << "\n"
    << "vertices: " << vertices_ << "\n"
    << "triangles: " << triangles_ << "\n"
    << "frame_id: " << frame_id_ << "\n";
  for (const auto& kv : producer_diagnostics_) s << "producer " << kv.key << ": " << kv.value << "\n";
  std::printf("%s", s.str().c_str());
  std::fflush(stdout);
  if (!config_.summary_file.empty()) {
    // Written whole under another name, then renamed: a reader waiting for the file never sees half of it.
    const std::string partial = config_.summary_file + ".partial";
    {
      std::ofstream out(partial);
      out << s.str();
    }
    std::rename(partial.c_str(), config_.summary_file.c_str());
  }
  if (!config_.checksum_file.empty()) {
    const std::string partial = config_.checksum_file + ".partial";
    {
      std::ofstream out(partial);
      for (const auto& [stamp, sum] : checksums_) out << stamp.toNSec() << ' ' << sum << '\n';
    }
    std::rename(partial.c_str(), config_.checksum_file.c_str());
  }
  if (config_.shutdown_when_done) ros::shutdown();
}

}  // namespace gp_ros
