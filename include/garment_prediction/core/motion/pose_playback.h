#pragma once
// A stream of stamped poses played in simulated time: what a simulation driven live needs when one of its steps
// can take longer than the time between poses. Each step takes the pose one frame later than the last one, so
// the body moves at the stream's own speed whatever the step costs; a slow step makes the output lag instead of
// the motion running faster. Stamps are integer nanoseconds, so a step's output carries its pose's stamp exactly.

#include <cstdint>
#include <deque>
#include <optional>

#include "garment_prediction/core/body/smpl_pose.h"

namespace gp {

struct PosePlaybackConfig {
  double frame_dt_s = 1.0 / 30.0;  ///< simulated time per step [s], > 0
  /// Behind the newest pose by more than this (a slow simulation, or a gap in the stream), the playback restarts
  /// at the newest pose (the simulation must then restart its garment there: the motion in between is skipped, not
  /// played fast) [s], > 0.
  double max_lag_s = 1.0;
};

/// The pose a step is driven to, and what it stands for.
struct PlaybackPose {
  SmplPose pose;
  int64_t stamp_ns = 0;  ///< the stream's time of `pose` [ns] (the stamp to publish the step's output with)
  bool restart = false;  ///< first pose, a new stream, or the playback fell more than max_lag_s behind
};

class PosePlayback {
 public:
  /// A step lands on a pose's stamp within this many frames of where its clock would be.
  static constexpr double kSnapFrames = 0.25;

  explicit PosePlayback(PosePlaybackConfig config = PosePlaybackConfig());

  /// Adds a pose stamped `stamp_ns` [ns]. A stamp before the newest one, or `new_stream`, clears what was
  /// buffered and restarts the playback there (the caller's PoseGate rejects stray old stamps first); an equal
  /// stamp replaces the newest pose.
  void push(const SmplPose& pose, int64_t stamp_ns, bool new_stream = false);

  /// The pose for the next step: the playback's clock advances by frame_dt_s, but not past the newest pose (it
  /// then holds that pose until a newer one comes), and lands on a pose's stamp within kSnapFrames of a frame (a
  /// stream at the simulation's rate, with some jitter, is then played pose by pose, each step's output carrying
  /// its pose's stamp); between poses it is interpolated. Empty before the first pose.
  std::optional<PlaybackPose> next();

  /// How far the clock is behind the newest pose [s] (0 before the first).
  double lagS() const;
  /// Restarts because the playback fell behind by more than max_lag_s.
  long fellBehind() const { return fell_behind_; }

 private:
  struct Stamped {
    SmplPose pose;
    int64_t stamp_ns;
  };
  PosePlaybackConfig config_;
  int64_t frame_ns_, max_lag_ns_, snap_ns_;
  std::deque<Stamped> poses_;  ///< stamps increasing; the front is at or before the clock
  int64_t clock_ns_ = 0;
  bool restart_pending_ = false;
  long fell_behind_ = 0;
};

}  // namespace gp
