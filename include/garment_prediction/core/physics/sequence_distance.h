#pragma once
// How far two runs of one cloth are apart: the per-vertex distance between two sequences, frame by frame.

#include <vector>

#include "garment_prediction/core/physics/cloth_sequence.h"

namespace gp {

struct SequenceDistance {
  int frames = 0;                     ///< frames compared
  double mean_mm = 0.0;               ///< over every vertex of every compared frame
  double p99_mm = 0.0;                ///< 99th percentile over the same
  double worst_frame_mm = 0.0;        ///< the largest frame's mean
  std::vector<double> frame_mean_mm;  ///< each compared frame's mean, from `first` on
};

/// The distances between a's and b's vertices over frames [first, min(#a, #b)) [mm]. Throws InputError if their
/// vertex counts differ or no frame is left to compare.
SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, int first);

}  // namespace gp
