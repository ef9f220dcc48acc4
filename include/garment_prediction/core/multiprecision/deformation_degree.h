#pragma once
// How much each vertex of a simulated cloth deforms over a sequence, and its split into low / medium / high
// deformation regions (paper sec. 3.2, eq. 7).

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

enum class Region : std::uint8_t { kLow = 0, kMedium = 1, kHigh = 2 };

struct DeformationConfig {
  int samples = 20;              ///< P, the number of sampled frames (paper: 10-30 by scene)
  int interval_frames = 0;       ///< frames between samples; 0 = spread the P samples evenly over the sequence
  int first_frame = 0;           ///< first sampled frame (skip a settling ramp, for example)
  int smoothing_iterations = 1;  ///< 1-ring averages of the degree before thresholding (0 = none): a vertex's
                                 ///< region follows its neighbourhood, so regions are patches, not speckle
};

/// The frames `config` samples from a sequence of `num_frames`: first_frame + p * interval for p < P.
/// Throws InputError if P < 1, the interval is negative, or the samples do not fit in the sequence.
std::vector<int> sampledFrames(int num_frames, const DeformationConfig& config);

/// Eq. 7: F_i = 1/P sum_p RQ_C_i(frame p), the Rayleigh-quotient curvature (curvature.h) averaged over the sampled
/// frames, then smoothed. frames: T frames of #V x 3 [m] on faces F. Throws InputError if a frame's size differs
/// from the topology's or a sampled frame is not finite.
Eigen::VectorXd deformationDegree(const std::vector<MatrixX3fR>& frames, const MatrixX3iR& F,
                                  const MeshTopology& topology, const DeformationConfig& config);

/// Two thresholds on the degree: below t_low is low, above t_high is high, between is medium.
struct RegionThresholds {
  double t_low = 0.0;
  double t_high = 0.0;
};

/// Thresholds that put `low_fraction` of the vertices in the low region and `high_fraction` in the high region
/// (quantiles of `degree`). Throws InputError unless both fractions are in [0, 1] with a sum at most 1.
RegionThresholds thresholdsFromFractions(const Eigen::VectorXd& degree, double low_fraction, double high_fraction);

/// Labels each vertex. Throws InputError unless t_low <= t_high (both finite).
std::vector<Region> classifyVertices(const Eigen::VectorXd& degree, const RegionThresholds& thresholds);

}  // namespace gp
