#pragma once
// Counters for a node's diagnostics: inputs received and rejected, outputs published, rate and latency.

#include <string>

#include <ros/time.h>

namespace gp_ros {

struct RateStats {
  long received = 0;
  long rejected = 0;
  long published = 0;
  long skipped_no_subscriber = 0;
  std::string last_rejection;

  /// Records one published output whose input carried `stamp`; latency is measured against the wall clock.
  void onPublished(const ros::Time& stamp);
  /// Publish rate over the window since the last reset() [Hz].
  double rateHz() const;
  double meanLatencyMs() const { return latency_n_ ? latency_sum_ms_ / latency_n_ : 0.0; }
  double maxLatencyMs() const { return latency_max_ms_; }
  /// Starts a new window for rate and latency (counts are kept).
  void reset();

 private:
  ros::WallTime window_start_ = ros::WallTime::now();
  long window_published_ = 0;
  double latency_sum_ms_ = 0.0, latency_max_ms_ = 0.0;
  long latency_n_ = 0;
};

}  // namespace gp_ros
