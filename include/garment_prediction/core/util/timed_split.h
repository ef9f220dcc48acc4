#pragma once
// Contiguous parts of a loop for a team of threads, sized so that each thread takes the same time: each part's
// width follows the time each thread took over its part the last time. For loops whose items cost unevenly along
// the range (a cloth's vertices in contact cost more than free ones) and that must keep a thread on the same items
// from run to run (its cache holds them: handing out chunks dynamically made the cloth's sweeps 40 % slower). The
// parts change the time only, never what is computed, where the items are independent.

#include <utility>
#include <vector>

namespace gp {

class TimedSplit {
 public:
  /// Each part as wide as a thread's share can get at least (min(kMinShare, 1 / (2 threads)): a slow thread keeps
  /// being measured).
  static constexpr double kMinShare = 0.05;

  /// `loops` loops (each with its own parts; they may differ in length from run to run) on `threads` threads
  /// (>= 1). Each thread count keeps the parts it learnt (a solver switches between one thread and two as the
  /// machine's load changes); a loop never split on this count starts even.
  void resize(int loops, int threads);
  int loops() const { return loops_; }
  int threads() const { return threads_; }

  /// Thread t's items [first, last) of loop `loop`'s n.
  std::pair<int, int> part(int loop, int n, int t) const;
  /// Thread t took `seconds` over its part of loop `loop` (each thread records its own slot: no race).
  void record(int loop, int t, double seconds) { seconds_[loop * threads_ + t] = seconds; }
  /// From the times recorded since the last call (by one thread, after the team has finished): each loop's parts
  /// moved half way towards where the cost per item, taken as even within each thread's last part, gives every
  /// thread the same time.
  void rebalance();

 private:
  int loops_ = 0, threads_ = 1;
  /// Per thread count, per loop: threads + 1 ascending shares of its items, from 0 to 1.
  std::vector<std::vector<double>> bounds_by_threads_;
  std::vector<double> seconds_;  ///< per loop and thread, the last recorded time (negative: none)
  std::vector<double> next_;     ///< rebalance()'s scratch (the sweeps allocate nothing)
};

}  // namespace gp
