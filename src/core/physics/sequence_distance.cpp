#include "garment_prediction/core/physics/sequence_distance.h"

#include <algorithm>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, int first) {
  if (a.rest.V.rows() != b.rest.V.rows()) {
    throw InputError("sequence distance: " + std::to_string(a.rest.V.rows()) + " vertices against " +
                     std::to_string(b.rest.V.rows()));
  }
  const size_t end = std::min(a.frames.size(), b.frames.size());
  if (first < 0 || static_cast<size_t>(first) >= end) {
    throw InputError("sequence distance: no frame to compare from frame " + std::to_string(first) + " (the runs have " +
                     std::to_string(a.frames.size()) + " and " + std::to_string(b.frames.size()) + ")");
  }
  SequenceDistance r;
  std::vector<float> all;
  double sum = 0.0;
  for (size_t t = first; t < end; ++t) {
    const Eigen::VectorXf d = 1000.0f * (a.frames[t] - b.frames[t]).rowwise().norm();
    all.insert(all.end(), d.data(), d.data() + d.size());
    sum += d.cast<double>().sum();
    r.frame_mean_mm.push_back(d.cast<double>().mean());
    r.worst_frame_mm = std::max(r.worst_frame_mm, r.frame_mean_mm.back());
  }
  r.frames = static_cast<int>(end) - first;
  r.mean_mm = sum / all.size();
  std::nth_element(all.begin(), all.begin() + all.size() * 99 / 100, all.end());
  r.p99_mm = all[all.size() * 99 / 100];
  return r;
}

}  // namespace gp
