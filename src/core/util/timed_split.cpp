#include "garment_prediction/core/util/timed_split.h"

#include <algorithm>
#include <cmath>

namespace gp {

namespace {
void appendEven(std::vector<double>& bounds, int threads) {
  for (int t = 0; t <= threads; ++t) bounds.push_back(static_cast<double>(t) / threads);
}
}  // namespace

void TimedSplit::resize(int loops, int threads) {
  threads_ = std::max(1, threads);
  loops_ = std::max(0, loops);
  if (static_cast<int>(bounds_by_threads_.size()) <= threads_) bounds_by_threads_.resize(threads_ + 1);
  std::vector<double>& bounds = bounds_by_threads_[threads_];
  while (static_cast<int>(bounds.size()) < loops_ * (threads_ + 1)) appendEven(bounds, threads_);
  seconds_.assign(bounds.size() / (threads_ + 1) * threads_, -1.0);
}

std::pair<int, int> TimedSplit::part(int loop, int n, int t) const {
  const double* b = &bounds_by_threads_[threads_][loop * (threads_ + 1)];
  const auto at = [&](int k) { return k == threads_ ? n : static_cast<int>(std::floor(n * b[k] + 0.5)); };
  return {at(t), at(t + 1)};
}

void TimedSplit::rebalance() {
  const int T = threads_;
  const double min_share = std::min(kMinShare, 0.5 / T);
  for (int loop = 0; loop < loops_ && T > 1; ++loop) {
    double* b = &bounds_by_threads_[T][loop * (T + 1)];
    const double* s = &seconds_[loop * T];
    double total = 0.0;
    bool complete = true;
    for (int t = 0; t < T; ++t) {
      complete = complete && s[t] >= 0.0;
      total += std::max(0.0, s[t]);
    }
    if (!complete || !(total > 0.0) || !std::isfinite(total)) continue;
    // The cumulative time along the items, linear within each part; where it passes k / T of the total.
    std::vector<double>& next = next_;
    next.assign(T + 1, 0.0);
    next[T] = 1.0;
    int part = 0;
    double before = 0.0;  // time of the parts left of `part`
    for (int k = 1; k < T; ++k) {
      const double target = total * k / T;
      while (part < T - 1 && before + s[part] < target) before += s[part++];
      const double fraction = s[part] > 0.0 ? std::clamp((target - before) / s[part], 0.0, 1.0) : 0.5;
      next[k] = 0.5 * b[k] + 0.5 * (b[part] + fraction * (b[part + 1] - b[part]));
    }
    for (int k = 1; k < T; ++k) next[k] = std::max(next[k], next[k - 1] + min_share);
    for (int k = T - 1; k >= 1; --k) next[k] = std::min(next[k], next[k + 1] - min_share);
    std::copy(next.begin(), next.end(), b);
  }
  std::fill(seconds_.begin(), seconds_.end(), -1.0);
}

}  // namespace gp
