#include "garment_prediction/ros/rate_stats.h"

#include <algorithm>

namespace gp_ros {

void RateStats::onPublished(const ros::Time& stamp) {
  ++published;
  ++window_published_;
  const double latency_ms = (ros::Time::now() - stamp).toSec() * 1000.0;
  latency_sum_ms_ += latency_ms;
  latency_max_ms_ = std::max(latency_max_ms_, latency_ms);
  ++latency_n_;
}

double RateStats::rateHz() const {
  const double dt = (ros::WallTime::now() - window_start_).toSec();
  return dt > 0 ? window_published_ / dt : 0.0;
}

void RateStats::reset() {
  window_start_ = ros::WallTime::now();
  window_published_ = 0;
  latency_sum_ms_ = latency_max_ms_ = 0.0;
  latency_n_ = 0;
}

}  // namespace gp_ros
