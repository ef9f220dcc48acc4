#include "garment_prediction/core/motion/pose_playback.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "garment_prediction/core/motion/motion.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

PosePlayback::PosePlayback(PosePlaybackConfig config) : config_(config) {
  if (!(config_.frame_dt_s > 0.0)) throw InputError("PosePlayback: frame_dt_s must be > 0");
  if (!(config_.max_lag_s > 0.0)) throw InputError("PosePlayback: max_lag_s must be > 0");
  frame_ns_ = std::max<int64_t>(1, std::llround(config_.frame_dt_s * 1e9));
  max_lag_ns_ = std::llround(config_.max_lag_s * 1e9);
  snap_ns_ = std::llround(kSnapFrames * frame_ns_);
}

void PosePlayback::push(const SmplPose& pose, int64_t stamp_ns, bool new_stream) {
  if (new_stream || poses_.empty() || stamp_ns < poses_.back().stamp_ns) {
    poses_.clear();
    clock_ns_ = stamp_ns;
    restart_pending_ = true;
  } else if (stamp_ns == poses_.back().stamp_ns) {
    poses_.pop_back();
  }
  poses_.push_back({pose, stamp_ns});
}

std::optional<PlaybackPose> PosePlayback::next() {
  if (poses_.empty()) return std::nullopt;
  const int64_t newest_ns = poses_.back().stamp_ns;
  bool restart = restart_pending_;
  if (restart) {
    clock_ns_ = poses_.front().stamp_ns;
  } else if (newest_ns - clock_ns_ > max_lag_ns_) {
    clock_ns_ = newest_ns;
    restart = true;
    ++fell_behind_;
  } else {
    const int64_t previous_ns = clock_ns_;
    clock_ns_ = std::min(clock_ns_ + frame_ns_, newest_ns);
    for (const Stamped& p : poses_) {
      if (p.stamp_ns > clock_ns_ + snap_ns_) break;  // stamps increase: none later is near
      if (p.stamp_ns > previous_ns && std::llabs(p.stamp_ns - clock_ns_) <= snap_ns_) {
        clock_ns_ = p.stamp_ns;
        break;
      }
    }
  }
  restart_pending_ = false;
  // Keep one pose at or before the clock (the interpolation's left end).
  while (poses_.size() > 1 && poses_[1].stamp_ns <= clock_ns_) poses_.pop_front();
  PlaybackPose out;
  out.stamp_ns = clock_ns_;
  out.restart = restart;
  if (poses_.size() == 1 || clock_ns_ <= poses_[0].stamp_ns) {
    out.pose = poses_.front().pose;
  } else {
    const double u = static_cast<double>(clock_ns_ - poses_[0].stamp_ns) / (poses_[1].stamp_ns - poses_[0].stamp_ns);
    out.pose = interpolatePoses(poses_[0].pose, poses_[1].pose, std::clamp(u, 0.0, 1.0));
  }
  return out;
}

double PosePlayback::lagS() const { return poses_.empty() ? 0.0 : 1e-9 * (poses_.back().stamp_ns - clock_ns_); }

}  // namespace gp
