#include "garment_prediction/core/multiprecision/deformation_degree.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "garment_prediction/core/mesh/curvature.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

std::vector<int> sampledFrames(int num_frames, const DeformationConfig& config) {
  if (config.samples < 1) throw InputError("deformation degree: samples P must be at least 1");
  if (config.interval_frames < 0) throw InputError("deformation degree: the sampling interval must not be negative");
  if (config.first_frame < 0 || config.first_frame >= num_frames) {
    throw InputError("deformation degree: first frame " + std::to_string(config.first_frame) + " is outside the " +
                     std::to_string(num_frames) + " frames of the sequence");
  }
  const int available = num_frames - config.first_frame;
  const int interval = config.interval_frames > 0 ? config.interval_frames : std::max(1, available / config.samples);
  const long last = config.first_frame + static_cast<long>(interval) * (config.samples - 1);
  if (last >= num_frames) {
    throw InputError("deformation degree: " + std::to_string(config.samples) + " samples every " +
                     std::to_string(interval) + " frames from frame " + std::to_string(config.first_frame) +
                     " need " + std::to_string(last + 1) + " frames, the sequence has " + std::to_string(num_frames));
  }
  std::vector<int> frames(config.samples);
  for (int p = 0; p < config.samples; ++p) frames[p] = config.first_frame + p * interval;
  return frames;
}

Eigen::VectorXd deformationDegree(const std::vector<MatrixX3fR>& frames, const MatrixX3iR& F,
                                  const MeshTopology& topology, const DeformationConfig& config) {
  if (config.smoothing_iterations < 0) throw InputError("deformation degree: smoothing iterations must not be negative");
  const int n = topology.num_vertices;
  Eigen::VectorXd degree = Eigen::VectorXd::Zero(n);
  const std::vector<int> sampled = sampledFrames(static_cast<int>(frames.size()), config);
  for (const int t : sampled) {
    if (frames[t].rows() != n) {
      throw InputError("deformation degree: frame " + std::to_string(t) + " has " + std::to_string(frames[t].rows()) +
                       " vertices, the mesh " + std::to_string(n));
    }
    if (!frames[t].allFinite()) throw InputError("deformation degree: frame " + std::to_string(t) + " is not finite");
    degree += rayleighQuotientCurvature(frames[t].cast<double>(), F, topology);
  }
  degree /= static_cast<double>(sampled.size());
  Eigen::VectorXd next(n);
  for (int it = 0; it < config.smoothing_iterations; ++it) {
    for (int i = 0; i < n; ++i) {
      double sum = degree[i];
      for (int r = topology.ring_start[i]; r < topology.ring_start[i + 1]; ++r) sum += degree[topology.ring[r]];
      next[i] = sum / (1.0 + topology.ring_start[i + 1] - topology.ring_start[i]);
    }
    degree.swap(next);
  }
  return degree;
}

RegionThresholds thresholdsFromFractions(const Eigen::VectorXd& degree, double low_fraction, double high_fraction) {
  if (!(low_fraction >= 0.0 && high_fraction >= 0.0 && low_fraction + high_fraction <= 1.0)) {
    throw InputError("region fractions: low " + std::to_string(low_fraction) + " and high " +
                     std::to_string(high_fraction) + " must be in [0, 1] with a sum of at most 1");
  }
  if (degree.size() == 0) throw InputError("region fractions: no vertices");
  std::vector<double> sorted(degree.data(), degree.data() + degree.size());
  std::sort(sorted.begin(), sorted.end());
  const int n = static_cast<int>(sorted.size());
  const int n_low = static_cast<int>(std::lround(low_fraction * n));
  const int n_high = static_cast<int>(std::lround(high_fraction * n));
  // Midpoints between neighbouring sorted values, so exactly n_low values fall below t_low and n_high above t_high
  // (ties aside); the ends sit just outside the data.
  const auto cut = [&](int below) {
    if (below <= 0) return sorted.front() - 1.0;
    if (below >= n) return sorted.back() + 1.0;
    return 0.5 * (sorted[below - 1] + sorted[below]);
  };
  RegionThresholds t{cut(n_low), cut(n - n_high)};
  t.t_high = std::max(t.t_high, t.t_low);
  return t;
}

std::vector<Region> classifyVertices(const Eigen::VectorXd& degree, const RegionThresholds& thresholds) {
  if (!(std::isfinite(thresholds.t_low) && std::isfinite(thresholds.t_high) && thresholds.t_low <= thresholds.t_high)) {
    throw InputError("region thresholds: need finite t_low <= t_high, got " + std::to_string(thresholds.t_low) + " and " +
                     std::to_string(thresholds.t_high));
  }
  std::vector<Region> labels(degree.size());
  for (int i = 0; i < degree.size(); ++i) {
    labels[i] = degree[i] < thresholds.t_low ? Region::kLow
                : degree[i] > thresholds.t_high ? Region::kHigh
                                                : Region::kMedium;
  }
  return labels;
}

}  // namespace gp
