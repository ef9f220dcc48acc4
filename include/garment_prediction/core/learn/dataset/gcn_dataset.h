#pragma once
// A garment dataset (garment_dataset.h) loaded for the GCN: every sequence carried onto the mesh the model
// predicts on (the multi-precision division, or the original garment for the single-precision baseline). A sequence
// holds its poses and physics; its body frames (skinned garment, per-vertex frames, joints) and the physics residual
// r = R^T (X - S) are made from them frame by frame when read, so a loaded frame costs its physics alone (12 bytes a
// vertex, against 72 with the frames and residuals kept: the long sleeves' 76 sequences took 12 GB so).

#include <algorithm>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_features.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"

namespace gp {

/// The body frames (gcn_features.h) of one body shape, made when asked: the garment skinned on the body of that
/// shape, bound at the template body and carried to the shape as the truth grades it.
class BodyFrameMaker {
 public:
  BodyFrameMaker(std::shared_ptr<const BodyModel> body_model, const TriangleMesh& garment_rest, const Betas& betas);
  /// `pose`'s body frame into out (resized only when its size differs). Safe from several threads (one at a time:
  /// the skinner has scratch buffers); equal to the bit whatever was made before.
  void make(const SmplPose& pose, BodyFrame& out) const;

 private:
  mutable std::mutex mutex_;
  std::unique_ptr<SmplBody> body_;
  std::unique_ptr<GarmentSkinner> skinner_;
};

struct GcnSequence {
  DatasetSequenceSpec spec;          ///< how it was simulated: name, motion, shape, split
  std::vector<SmplPose> poses;       ///< T
  std::vector<MatrixX3fR> physics;   ///< T x (N x 3) [m], the physics positions on the model's mesh
  std::shared_ptr<const BodyFrameMaker> body;  ///< its body's shape (spec.betas) on the model's mesh
  /// Validation sequences of multi-precision data: the physics on the original garment (what gp eval compares
  /// with); empty otherwise.
  std::vector<MatrixX3fR> original_physics;
  /// The sequence file's first motion frame (ClothSequence::first_motion_frame): training and every metric start
  /// there; 0 with first_motion_frame_recorded false for a file made before the marker.
  int first_motion_frame = 0;
  bool first_motion_frame_recorded = true;
  LimbClearance limbs;  ///< the opening its truth gave the poses (its scene's; none in a file without its scene)
  int frames() const { return static_cast<int>(poses.size()); }
  /// Frame t's body frame into out.
  void bodyFrame(int t, BodyFrame& out) const { body->make(poses.at(t), out); }
  /// Frame t's physics residual r = R^T (X - S) into out, `at_t` being frame t's body frame.
  void residual(int t, const BodyFrame& at_t, MatrixX3fR& out) const {
    residualFromPositions(at_t, physics.at(t), out);
  }
  /// The first frame trained on and scored: the first motion frame, at least 1 (a frame needs the one before).
  int firstScoredFrame() const { return std::max(1, first_motion_frame); }
  /// The first frame of the block held out of training at the sequence's end (the paper's protocol: the last
  /// `share` of its scored frames, GcnTrainConfig::held_out_share); frames() for share 0.
  int heldOutFrom(double share) const {
    const int first = firstScoredFrame();
    return share > 0 ? first + static_cast<int>((1.0 - share) * (frames() - first)) : frames();
  }
};

struct GcnDataset {
  std::string dir;
  std::string garment_name;
  TriangleMesh garment;              ///< the model's mesh in the body's rest pose [m]
  TriangleMesh source_garment;       ///< the garment the dataset was simulated on (the division's original)
  bool multiprecision = true;
  double fps = 30.0;
  std::shared_ptr<const BodyModel> body_model;
  std::vector<GcnSequence> sequences;
  MatrixX3fR rest_relative;          ///< garment rest positions relative to the rest pelvis (zero shape) [m]
  /// Per vertex of the model's mesh, its share of the original garment's vertices (the division's
  /// MeshTransfer::sourceShares, scaled to mean 1; ones on the original mesh): the multi-precision mesh has more
  /// vertices where the cloth folds, so an unweighted loss over it is not the error gp eval measures on the
  /// original garment.
  Eigen::VectorXf original_share;
  MeshTransfer original_from_mp;     ///< multi-precision data: the division's map back to the original garment
  LimbClearance limbs;               ///< its sequences' (which must agree): what a model trained on it records
};

struct GcnDatasetOptions {
  bool multiprecision = true;        ///< false: the original garment (single-precision baseline)
  /// Which of the plan's sequences to load (kNone: the garment, division and body only, for sequences from
  /// elsewhere).
  enum class Split { kAll, kTraining, kValidation, kNone } split = Split::kAll;
  int stride = 1;                    ///< every stride-th sequence of the split, from its first (>= 1)
  std::string body_model_path;       ///< the mannequin
};

/// One sequence of the plan's kind, loaded for the model's mesh of `data` (carried through `division` when the data
/// is multi-precision): body frames with `spec`'s shape, residuals, physics. Throws FileError naming the file.
GcnSequence loadGcnSequence(const std::string& path, const DatasetSequenceSpec& spec, const GcnDataset& data,
                            const MultiPrecisionSequence& division);

/// Rolls `model` out over `seq` from its physics state at `first_frame` (>= 1), or with 0 from the run-time start
/// (GcnPredictor::start: the skinned garment at frame 0, what gp eval and garment_node do), feeding its own output
/// back every frame, through the fused pass on `threads` threads. X_out gets the positions of frames
/// first_frame..T-1 [m]. With `teacher_forcing` every step starts from the physics state instead (the one-step
/// error; first_frame >= 1).
void rolloutGcn(const GcnModel& model, const GcnDataset& data, const GcnSequence& seq, int first_frame,
                std::vector<MatrixX3fR>& X_out, int threads = 1, bool teacher_forcing = false);

/// The recent-motion features (gcn_features.h) of frame `next` of `seq`, whose body frame `at_next` is given, into
/// X_out; `past` holds the lags' frames made for it.
void historyFeatures(const GcnSequence& seq, int next, const BodyFrame& at_next, const std::vector<int>& lags,
                     std::vector<BodyFrame>& past, float* X_out);

/// Mean vertex distance [m] between two runs of frames (same shapes).
double meanVertexDistance(const std::vector<MatrixX3fR>& a, const std::vector<MatrixX3fR>& b, size_t b_offset = 0);

/// The mean vertex distance [m] of a rollout X (frames first_frame.. of `seq`, on the model's mesh) from physics on
/// the original garment, as gp eval measures it: multi-precision frames are carried back through the division
/// (its representation error counts) and compared with the original physics.
double originalGarmentErrorM(const GcnDataset& data, const GcnSequence& seq, const std::vector<MatrixX3fR>& X,
                             int first_frame);

/// Loads `dir` (plan.yaml, the sequences, division.h5). Throws FileError naming the file that is missing or wrong.
GcnDataset loadGcnDataset(const std::string& dir, const GcnDatasetOptions& options);

}  // namespace gp
