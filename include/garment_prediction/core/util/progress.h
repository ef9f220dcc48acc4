#pragma once
// A terminal progress line with rate and ETA for long CLI work (writes to stderr, at most every 0.2 s).

#include <chrono>
#include <string>

namespace gp {

class Progress {
 public:
  Progress(std::string label, long total);
  /// Marks `done` of `total` items finished.
  void update(long done);
  /// Prints the final line with the elapsed time.
  void finish();

 private:
  std::string label_;
  long total_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
};

}  // namespace gp
