#include "garment_prediction/core/util/progress.h"

#include <cstdio>

namespace gp {

Progress::Progress(std::string label, long total)
    : label_(std::move(label)), total_(total), start_(std::chrono::steady_clock::now()), last_print_(start_) {}

void Progress::update(long done) {
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ < std::chrono::milliseconds(200) && done < total_) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = done > 0 ? elapsed * (total_ - done) / done : 0.0;
  std::fprintf(stderr, "\r%s: %ld/%ld (%.0f%%)  %.1f s elapsed, ETA %.1f s   ", label_.c_str(), done, total_,
               total_ > 0 ? 100.0 * done / total_ : 100.0, elapsed, eta);
  std::fflush(stderr);
}

void Progress::finish() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "\r%s: %ld/%ld done in %.1f s%30s\n", label_.c_str(), total_, total_, elapsed, "");
}

}  // namespace gp
