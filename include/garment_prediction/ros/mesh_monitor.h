#pragma once
// mesh_monitor: a separate subscriber that measures what the pipeline delivers: the mesh rate, the latency
// from the pose stamp to mesh arrival, and poses whose mesh never came (dropped). It also keeps the producing
// node's last diagnostics. Prints a summary and optionally writes it to a file when its measuring time is over,
// then shuts the node down (unless told not to: several monitors in one nodelet manager).

#include <set>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>

#include "garment_prediction/SmplPose.h"
#include "garment_prediction/TriangleMesh.h"

namespace gp_ros {

struct MeshMonitorConfig {
  std::string mesh_topic = "garment/mesh";
  std::string pose_topic = "smpl_pose";
  double warmup_s = 1.0;     ///< ignored at the start [s]
  double duration_s = 10.0;  ///< measuring window after warm-up [s]
  std::string summary_file;  ///< also write the summary here (empty = only print)
  std::string diagnostics_name = "garment_node: garment";  ///< the producer's diagnostic status to report
  /// Shut ROS down once the summary is out (a standalone node); false leaves a nodelet manager and its other
  /// monitors running (crowd.launch).
  bool shutdown_when_done = true;
  /// Also write every mesh received (in the window or not) as a line "stamp_ns fnv1a64_of_its_vertices" here, so two
  /// runs of the same poses (live and a replayed bag) can be compared mesh by mesh. Empty: none.
  std::string checksum_file;
};

class MeshMonitor {
 public:
  MeshMonitor(ros::NodeHandle& nh, const MeshMonitorConfig& config);
  MeshMonitor(const MeshMonitor&) = delete;
  MeshMonitor& operator=(const MeshMonitor&) = delete;

 private:
  void onPose(const garment_prediction::SmplPose::ConstPtr& msg);
  void onMesh(const garment_prediction::TriangleMesh::ConstPtr& msg);
  void onDiagnostics(const diagnostic_msgs::DiagnosticArray::ConstPtr& msg);
  void finish();
  bool measuring(const ros::WallTime& now) const;

  MeshMonitorConfig config_;
  ros::Subscriber pose_sub_, mesh_sub_, diagnostics_sub_;
  std::vector<diagnostic_msgs::KeyValue> producer_diagnostics_;
  ros::WallTimer done_timer_;
  ros::WallTime start_, window_begin_, window_end_;
  std::set<ros::Time> pending_poses_;  ///< stamps of poses in the window not yet seen as a mesh
  std::set<ros::Time> early_meshes_;   ///< meshes that arrived before their pose reached this node
  long poses_ = 0, meshes_ = 0;
  size_t vertices_ = 0, triangles_ = 0;
  double latency_sum_ms_ = 0, latency_max_ms_ = 0;
  std::vector<double> latencies_ms_;  ///< every mesh in the window, for the 99th percentile
  ros::WallTime first_mesh_, last_mesh_;
  std::string frame_id_;
  std::vector<std::pair<ros::Time, uint64_t>> checksums_;  ///< checksum_file's lines, every mesh received
};

}  // namespace gp_ros
