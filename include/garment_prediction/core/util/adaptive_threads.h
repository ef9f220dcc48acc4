#pragma once
// One thread or several, chosen step after step by timing the steps themselves. A ROS system is never idle: with
// another process on a core, a team of two OpenMP threads waits for the one that shares its core, and a step got
// 2-4x slower than on one thread (the simulator's 10k shirt 4.2x, the GCN 2.5x; README). Nothing depends on the
// count but the time.

namespace gp {

class AdaptiveThreads {
 public:
  /// Steps between tries of the count not in use (the machine's load changes).
  static constexpr long kProbeSteps = 30;

  /// Chooses between 1 and max_threads (>= 1; 1: always one); adapt false: always max_threads.
  explicit AdaptiveThreads(int max_threads = 1, bool adapt = true);

  /// The count for the next step.
  int threads() const { return threads_; }
  /// The step just run on threads() took step_ms; chooses the next count. The first step is not counted (first
  /// touches of memory, the thread pool starting); the second runs on max_threads, the third on one; then a running
  /// mean per count, the other count probed every kProbeSteps steps. One thread must be 10 % faster to be chosen,
  /// so timing noise on an idle machine keeps every core.
  void record(double step_ms);

 private:
  int max_threads_;
  bool adapt_;
  int threads_;
  double step_ms_[2] = {-1.0, -1.0};  ///< running mean step time on one and on max_threads threads
  long steps_ = 0;
  bool probing_ = false;              ///< this step tries the count not in use
};

}  // namespace gp
