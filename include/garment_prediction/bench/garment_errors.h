#pragma once
// How far a predicted garment sequence is from its physics truth: per-vertex distance, per-edge strain and how much
// of it is inside the body. The figures of gp eval's rows (the benchmark CSV's columns).
//
// Every function compares pred[t] with truth[first + t] (the same vertices), scored from t = skip on: the frames
// before are the truth's pre-roll (ClothSequence::first_motion_frame), which no method is judged on.

#include <vector>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"
#include "garment_prediction/core/multiprecision/deformation_degree.h"

namespace gp {

struct GarmentErrors {
  double mean_mm = 0, p99_mm = 0, max_mm = 0;  ///< over every scored vertex of every scored frame
  double worst_frame_mm = 0;                    ///< the largest of the scored frames' means
  double inside_pct = 0, inside_depth_mm = 0;  ///< vertices inside the body (HOOD's count) and their mean depth
  double strain_error_pct = 0;                 ///< mean |edge strain - physics' edge strain| [% of rest length]
  double at_100_mm = 0, at_end_mm = 0;         ///< mean error over frames 90-109 and over the last 20 frames
  /// Mean error over the first and the last tenth of the frames after the pre-roll (at least 20 frames each): the
  /// drift over a long rollout with the poses' own spread averaged out (20 frames of one pose can be 40 or 60 mm).
  double first_tenth_mm = 0, last_tenth_mm = 0;
  double high_mm = 0;  ///< mean error over the vertices `labels` marks high (0 without labels)
  /// Self-intersecting face pairs per frame (countSelfIntersections), the mean and the largest over every 20th
  /// scored frame (-1: not counted).
  double self_pairs_mean = -1, self_pairs_max = -1;
};

/// The distance figures [mm]; `labels` (empty, or one per vertex) gives high_mm. The window figures (at_100_mm,
/// at_end_mm, the tenths) count every frame's mean, the pre-roll's too where a window reaches it.
GarmentErrors garmentErrors(const std::vector<MatrixX3fR>& pred, const std::vector<MatrixX3fR>& truth, size_t first,
                            size_t skip, const std::vector<Region>& labels = {});

/// Sets inside_pct and inside_depth_mm over every 5th scored frame: `body` (shaped, with primitives: the mannequin)
/// posed by poses[first + t], its analytic distance.
void addPenetration(const std::vector<MatrixX3fR>& pred, const std::vector<SmplPose>& poses, size_t first, size_t skip,
                    const SmplBody& body, GarmentErrors& errors);

/// Sets self_pairs_mean and self_pairs_max over every 20th scored frame of pred on `mesh`'s faces.
void addSelfIntersections(const std::vector<MatrixX3fR>& pred, size_t skip, const TriangleMesh& mesh,
                          GarmentErrors& errors);

/// Mean absolute difference of each edge's strain (against `mesh`'s rest lengths) between pred and truth over every
/// 5th scored frame [% of rest length].
double strainErrorPct(const std::vector<MatrixX3fR>& pred, const std::vector<MatrixX3fR>& truth, size_t first,
                      size_t skip, const TriangleMesh& mesh);

}  // namespace gp
