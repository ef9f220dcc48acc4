#pragma once
// Counters for a node's diagnostics (inputs received and rejected, outputs published, rate and latency), and the
// throttle that keeps heavy outputs (markers) at a bounded rate.

#include <string>

#include <ros/time.h>

namespace gp_ros {

/// Lets an output through at most `max_rate_hz` times per second (wall clock); 0 lets everything through.
class Throttle {
 public:
  explicit Throttle(double max_rate_hz = 0.0) : max_rate_hz_(max_rate_hz) {}
  bool due(const ros::WallTime& now) const { return max_rate_hz_ <= 0 || (now - last_).toSec() >= 1.0 / max_rate_hz_; }
  void mark(const ros::WallTime& now) { last_ = now; }

 private:
  double max_rate_hz_;
  ros::WallTime last_;
};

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
