#include "garment_prediction/core/physics/sequence_distance.h"

#include <algorithm>
#include <limits>
#include <string>

#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

/// The distances of frame ta of a from frame tb of b per vertex [mm]: in float as the frames are stored, or in the
/// pelvis frames of their poses.
Eigen::VectorXf distancesMm(const ClothSequence& a, size_t ta, const ClothSequence& b, size_t tb,
                            bool in_pelvis_frame) {
  if (!in_pelvis_frame) return 1000.0f * (a.frames[ta] - b.frames[tb]).rowwise().norm();
  auto local = [](const ClothSequence& s, size_t t) {
    const SmplPose& p = s.poses[t];
    // Row vectors: (x - trans) R is R^T (x - trans), the vertex in the pelvis's axes.
    return Eigen::MatrixX3d((s.frames[t].cast<double>().rowwise() - p.trans_m.transpose()) *
                            axisAngleToMatrix(p.jointAxisAngle(0)));
  };
  return (1000.0 * (local(a, ta) - local(b, tb)).rowwise().norm()).cast<float>();
}

}  // namespace

SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, const SequenceAlignment& align) {
  if (a.rest.V.rows() != b.rest.V.rows()) {
    throw InputError("sequence distance: " + std::to_string(a.rest.V.rows()) + " vertices against " +
                     std::to_string(b.rest.V.rows()));
  }
  if (align.in_pelvis_frame && (a.poses.empty() || b.poses.empty())) {
    throw InputError("sequence distance: the pelvis frame needs both runs' poses (a run without a body has none)");
  }
  const int a_first = align.a_first, b_first = align.b_first >= 0 ? align.b_first : align.a_first;
  long available = std::min(static_cast<long>(a.frames.size()) - a_first, static_cast<long>(b.frames.size()) - b_first);
  if (align.frames >= 0) available = std::min<long>(available, align.frames);
  if (a_first < 0 || available <= 0) {
    throw InputError("sequence distance: no frame to compare from frame " + std::to_string(a_first) + " of a and " +
                     std::to_string(b_first) + " of b (the runs have " + std::to_string(a.frames.size()) + " and " +
                     std::to_string(b.frames.size()) + ")");
  }
  SequenceDistance r;
  std::vector<float> all;
  double sum = 0.0;
  for (long k = 0; k < available; ++k) {
    const Eigen::VectorXf d = distancesMm(a, a_first + k, b, b_first + k, align.in_pelvis_frame);
    all.insert(all.end(), d.data(), d.data() + d.size());
    sum += d.cast<double>().sum();
    r.frame_mean_mm.push_back(d.cast<double>().mean());
    r.worst_frame_mm = std::max(r.worst_frame_mm, r.frame_mean_mm.back());
  }
  r.frames = static_cast<int>(available);
  r.mean_mm = sum / all.size();
  std::nth_element(all.begin(), all.begin() + all.size() * 99 / 100, all.end());
  r.p99_mm = all[all.size() * 99 / 100];
  return r;
}

SequenceDistance sequenceDistance(const ClothSequence& a, const ClothSequence& b, int first) {
  SequenceAlignment align;
  align.a_first = first;
  return sequenceDistance(a, b, align);
}

int frameShowingPose(const ClothSequence& s, const SmplPose& pose, double* gap_rad) {
  if (s.poses.empty() || static_cast<size_t>(s.first_motion_frame) >= s.poses.size()) {
    throw InputError("frame showing a pose: the sequence has no motion frame with a pose");
  }
  int best = s.first_motion_frame;
  double best_gap = std::numeric_limits<double>::infinity();
  for (size_t t = s.first_motion_frame; t < s.poses.size(); ++t) {
    const double gap = (s.poses[t].pose_rad - pose.pose_rad).tail(kPoseDim - 3).cwiseAbs().maxCoeff();
    if (gap < best_gap) best_gap = gap, best = static_cast<int>(t);
  }
  if (gap_rad) *gap_rad = best_gap;
  return best;
}

}  // namespace gp
