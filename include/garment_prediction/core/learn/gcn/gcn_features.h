#pragma once
// The GCN's inputs for one step t -> t+1 (paper sec. 3.5: the garment predicted at t, the skinned garment at t+1,
// the joints at t and t+1), expressed so that the body's global placement never reaches the network:
//   - garment quantities in each vertex's skinning frame R_i (its blended joint rotation, orthonormalized), so a
//     root translation or heading change alone changes nothing;
//   - joint quantities in the pelvis frame.
// The network's state is the residual r_i = R_i^T (X_i - S_i) of the cloth X from the skinned garment S (the fine
// offset d of eq. 10, in the vertex's own frame); it predicts r at t+1 and X_{t+1} = S_{t+1} + R_i(t+1) r_i(t+1).

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/garment/garment_skinner.h"

namespace gp {

/// Garment vertex features, in R_i(t+1): r(t) [m], r(t) - r(t-1) [m], skinned velocity t -> t+1 and t-1 -> t
/// [m/s], gravity direction, rest position relative to the rest pelvis [m].
constexpr int kGcnGarmentFeatures = 18;
/// Joint features, in the pelvis frame at t+1: position relative to the pelvis [m], velocity t -> t+1 and
/// t-1 -> t [m/s], gravity direction.
constexpr int kGcnJointFeatures = 12;
/// Body shape features, once per frame: the skinned body's betas [unitless] (the pose code's input beside the
/// joints when a model has shape_input).
constexpr int kGcnShapeFeatures = kNumBetas;

/// Recent motion features per lag k: every joint's displacement over the last k frames (kNumJoints x 3).
constexpr int kGcnHistoryPerLag = kNumJoints * 3;
constexpr int kGcnMaxHistoryLag = 600;  ///< the longest lag a model may have [frames] (20 s at 30 Hz)
constexpr int kGcnMaxHistoryLags = 64;  ///< the most lags a model may have

using MatrixXfR = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatrixX9fR = Eigen::Matrix<float, Eigen::Dynamic, 9, Eigen::RowMajor>;
using JointsF = Eigen::Matrix<float, kNumJoints, 3, Eigen::RowMajor>;

/// The body side of one frame: what the features read of frame t besides the cloth.
struct BodyFrame {
  MatrixX3fR skinned_m;        ///< N x 3 skinned garment S (SMPL frame) [m]
  MatrixX9fR rotation;         ///< N x 9 per-vertex frames R_i, row-major 3 x 3 (columns: the frame's axes)
  JointsF joints_m;            ///< 24 x 3 joint positions [m]
  Eigen::Matrix3f pelvis_rotation;
  Eigen::Matrix<float, kGcnShapeFeatures, 1> betas;  ///< the shape the skinner's body has [unitless]
};

/// Fills `out` for `pose` (resizes only on the first call). The skinner's body must have the pose's shape.
void makeBodyFrame(GarmentSkinner& skinner, const SmplPose& pose, BodyFrame& out);

/// r = R^T (X - S) per vertex (N x 3), into r_out.
void residualFromPositions(const BodyFrame& frame, const MatrixX3fR& X_m, MatrixX3fR& r_out);
/// X = S + R r per vertex, into X_out.
void positionsFromResidual(const BodyFrame& frame, const MatrixX3fR& r, MatrixX3fR& X_out);

/// Per-garment constants the features read: rest positions relative to the pelvis of the body model's template
/// (zero shape) [m]. The same for every body shape, in training and at run time: the shape reaches the network
/// through its betas, and a shaped pelvis here moved every vertex's feature with the shape (run time used the
/// shaped body's while training used the template's, a skew on every body but the template).
MatrixX3fR restRelativeToPelvis(const BodyModel& body_model, const TriangleMesh& garment_rest);

/// Garment features (N x kGcnGarmentFeatures, row-major, into X_out which must have that size) for the step from
/// `cur` (t) to `next` (t+1), `prev` being t-1; r_cur and r_prev are the state at t and t-1; rows [begin, end).
void garmentFeatures(const BodyFrame& prev, const BodyFrame& cur, const BodyFrame& next, const MatrixX3fR& r_cur,
                     const MatrixX3fR& r_prev, const MatrixX3fR& rest_rel, double fps, float* X_out, int begin,
                     int end);

/// Joint features (24 x kGcnJointFeatures, row-major) for the same step.
void jointFeatures(const BodyFrame& prev, const BodyFrame& cur, const BodyFrame& next, double fps, float* X_out);

/// Recent motion (the pose code's input beside the joints with GcnModelConfig::history_lags), once per frame: for
/// each lag k, J_j(t+1) - J_j(t+1-k) for every joint j, in the pelvis frame at t+1 [m], lag after lag (24 x 3
/// each, kGcnHistoryPerLag). `past[l]` holds the joints at t+1-lags[l] (a frame before the stream's first is the
/// first: the caller clamps). A root translation or heading change alone changes nothing. Velocities (jointFeatures)
/// say how the body moves now; these say where it came from over the last seconds, which the cloth remembers
/// (README: a shirt's physics is a function of about the last two seconds of motion to within ~7 mm).
void historyFeatures(const BodyFrame& next, const JointsF* const* past, int n_lags, float* X_out);
/// The same for frame `next` of a recorded sequence (frames before its first clamped to the first).
void historyFeatures(const std::vector<BodyFrame>& body, int next, const std::vector<int>& lags, float* X_out);

}  // namespace gp
