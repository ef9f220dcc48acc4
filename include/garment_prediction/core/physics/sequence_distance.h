#pragma once
// How far two runs of one cloth are apart: the per-vertex distance between two sequences, frame by frame.

#include <vector>

#include "garment_prediction/core/body/smpl_pose.h"
#include "garment_prediction/core/physics/cloth_sequence.h"

namespace gp {

struct SequenceDistance {
  int frames = 0;                     ///< frames compared
  double mean_mm = 0.0;               ///< over every vertex of every compared frame
  double p99_mm = 0.0;                ///< 99th percentile over the same
  double worst_frame_mm = 0.0;        ///< the largest frame's mean
  std::vector<double> frame_mean_mm;  ///< each compared frame's mean, from `first` on
};

/// Which frames of two runs are compared, and in which frame of reference.
struct SequenceAlignment {
  int a_first = 0;   ///< a's first compared frame
  int b_first = -1;  ///< b's frame compared with a's a_first (the frames after follow in step); -1: a_first
  int frames = -1;   ///< frames compared; -1: as many as both runs have from there
  /// Each frame's vertices in its body's pelvis frame (the root's rotation and translation taken out), so that a
  /// placement of the whole body the runs do not share drops out. Needs both runs' poses.
  bool in_pelvis_frame = false;
};

/// The distances between a's and b's vertices over the aligned frames [mm]. Throws InputError if their vertex
/// counts differ, no frame is left to compare, or the pelvis frame is asked of a run without poses.
SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, const SequenceAlignment& align);

/// The same over frames [first, min(#a, #b)) of both.
SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, int first);

/// The motion frame of `s` (its pre-roll's held poses left out) whose body pose is nearest `pose`: the largest
/// difference of a joint's axis-angle over the joints below the root (whose rotation is where the body faces, not
/// its pose). Where one run shows a frame of another that took the same motion from another point. `gap_rad`, if
/// given, receives that difference. Throws InputError if `s` has no motion frame with a pose.
int frameShowingPose(const ClothSequence& s, const SmplPose& pose, double* gap_rad = nullptr);

}  // namespace gp
