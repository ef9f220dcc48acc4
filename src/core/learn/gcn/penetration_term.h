#pragma once
// Internal to the GCN trainer (gcn_trainer.cpp): the penetration term of its loss (SNUG's and HOOD's collision
// term, linearized): each predicted vertex measured against the body it is worn on, as posed in the frame it
// predicts, through the body's collider (its parts, their blend, cloth pinched between two parts left alone).
// For a vertex nearer the body than the clearance (or inside), the term is the depth it lacks, in metres,
// differentiable along the surface's normal at the detached prediction: -(n_local . (r - r_detached)), with n_local
// the normal in the vertex's frame R_i (r = R_i^T (X - S)). LibTorch only here and in the trainer's source.

#include <memory>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/physics/colliders.h"

namespace gp {

class PenetrationTerm {
 public:
  /// `data` and `model` must outlive the term. Bodies are made per sequence as it is first drawn.
  PenetrationTerm(const GcnDataset& data, const GcnModel& model, double clearance_m);

  /// The term of a minibatch: `pred` (rows x 3, the model's normalized output) predicts, for row k, vertex
  /// vertex[k] of frame frames[k / rows_per_frame] = (sequence, frame t + 1), from the state r_cur[k /
  /// rows_per_frame] (read with delta outputs). Weighed by `weight` (rows) and averaged over the rows.
  torch::Tensor operator()(const torch::Tensor& pred, const std::vector<std::pair<int, int>>& frames,
                           const std::vector<int32_t>& vertex, int rows_per_frame,
                           const std::vector<const MatrixX3fR*>& r_cur, const torch::Tensor& weight);

  /// Rows of the last call nearer the body than the clearance.
  int lastActive() const { return active_; }

 private:
  struct Body {
    std::unique_ptr<SmplBody> body;
    std::shared_ptr<BodyCollider> collider;
  };
  Body& bodyOf(int sequence);

  const GcnDataset& data_;
  const GcnModel& model_;
  double clearance_m_;
  std::vector<Body> bodies_;
  MatrixX3dR X_;  ///< scratch: one frame's predicted positions
  BodyFrame frame_;  ///< scratch: its body frame
  int active_ = 0;
};

}  // namespace gp
