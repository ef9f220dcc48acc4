#include "garment_prediction/core/util/adaptive_threads.h"

#include <algorithm>

namespace gp {

AdaptiveThreads::AdaptiveThreads(int max_threads, bool adapt)
    : max_threads_(std::max(1, max_threads)), adapt_(adapt && max_threads > 1), threads_(max_threads_) {}

void AdaptiveThreads::record(double step_ms) {
  if (!adapt_) return;
  ++steps_;
  const int slot = threads_ == 1 ? 0 : 1;
  // A probe's time replaces the mean: it is the news of a load that may have changed.
  if (steps_ > 1) step_ms_[slot] = probing_ || step_ms_[slot] < 0 ? step_ms : 0.7 * step_ms_[slot] + 0.3 * step_ms;
  int next = 1;
  probing_ = false;
  if (steps_ == 2) {
    next = 0;
    probing_ = true;
  } else if (steps_ > 2) {
    const int best = step_ms_[0] < 0.9 * step_ms_[1] ? 0 : 1;
    probing_ = steps_ % kProbeSteps == 0;
    next = probing_ ? 1 - best : best;
  }
  threads_ = next == 0 ? 1 : max_threads_;
}

}  // namespace gp
