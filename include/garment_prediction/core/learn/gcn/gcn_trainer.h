#pragma once
// Training the subgraph GCN (LibTorch; its headers stay in the source). Two stages:
//   1. one step, on minibatches of vertex subgraphs drawn across frames: the encoders run on the sampled frames'
//      nodes, the aggregation on the sampled vertices' rows of the table only; the state input r(t) carries
//      Gaussian noise (about the one-step error, MeshGraphNets) and the target is the true r(t+1) from the noisy
//      r(t), so the model learns to pull a drifted state back;
//   2. rollout: full frames unrolled over K steps from a physics state, each step fed the model's own detached
//      output, K rising with a curriculum (HOOD: 1 + iteration / rollout_ramp, at most rollout_max_steps),
//      gradients clipped.
// With weight_average, the model validated and returned is a running average of the weights over the last few
// hundred iterations, which smooths the epoch-to-epoch noise of one minibatch's last steps.
// The loss is eq. 14, the mean squared error of the predicted change of r (normalized per axis), or per vertex the
// Charbonnier distance in metres (GcnLoss), each vertex weighed by its share of the original garment
// (original_share_loss), plus, with penetration_weight, how far each vertex lacks a clearance from the body.
// Validation runs the fused pass (gcn_model.h) over whole validation sequences from the
// run-time start at frame 0 (rolloutGcn, as gp eval does) and reports the mean vertex error against physics [mm] from
// the first motion frame, every epoch.

#include <functional>
#include <string>

#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"

namespace gp {

/// The per-vertex loss.
enum class GcnLoss {
  kSquared,      ///< eq. 14: squared error of the normalized output, summed over the axes
  /// sqrt(|e|^2 + eps^2) - eps of the error e in metres (eps = charbonnier_eps_m): the distance gp eval averages,
  /// smooth at 0; a vertex far off (a torn truth edge) pulls linearly, not quadratically.
  kCharbonnier,
};

struct GcnTrainConfig {
  GcnModelConfig model;
  unsigned seed = 1;
  int epochs = 8;                     ///< stage 1 epochs
  int iterations_per_epoch = 300;
  int frames_per_batch = 8;           ///< frames drawn per minibatch
  int vertices_per_frame = 512;       ///< vertex subgraphs drawn per frame
  double learning_rate = 2e-3;        ///< Adam, halved at 50 % and 75 % of each stage
  double state_noise_m = 1e-3;        ///< std of the noise on r(t) and r(t-1) [m], about the one-step error
  /// A smooth field added to both r(t) and r(t-1), the shape of a rollout's drift: state_noise_blobs Gaussian
  /// offsets of this std per axis [m] at random garment vertices, each spread over the rest garment with the
  /// weight exp(-d^2 / (2 state_noise_radius_m^2)) of the rest distance d. 0: none.
  double state_noise_smooth_m = 0.0;
  double state_noise_radius_m = 0.15;
  int state_noise_blobs = 8;
  int rollout_epochs = 0;             ///< stage 2 epochs (0: none; only for models that see their state)
  int rollout_iterations_per_epoch = 100;
  int rollout_max_steps = 5;
  int rollout_ramp = 100;             ///< iterations per added unrolled step
  double rollout_learning_rate = 5e-4;
  double grad_clip = 1.0;             ///< global gradient norm limit
  /// true: each vertex's loss weighs its share of the original garment (GcnDataset::original_share), the error
  /// gp eval measures; false: every vertex of the model's mesh alike (the paper's eq. 14). Long sleeves: 47.0
  /// against 48.4 mm on the original garment, 53.6 against 53.1 mm where it folds (README).
  bool original_share_loss = true;
  GcnLoss loss = GcnLoss::kSquared;
  /// The paper's protocol: the last share of every training sequence's scored frames is held out of training (and
  /// of the normalization), to be scored by gp eval --training --held-out-share. 0: none.
  double held_out_share = 0.0;
  double charbonnier_eps_m = 1e-3;    ///< kCharbonnier: where the loss turns from quadratic to linear [m]
  /// Decay of the running average of the weights (Polyak; the warm-up min(decay, (1 + k) / (10 + k)) at iteration
  /// k): the model validated and returned is the average, training continues from the last iterate. 0: no average.
  /// 0.995 (about the last 200 iterations), long sleeves: 2-6 mm lower validation error than the last iterate over
  /// epochs 1-4, the same after the sixth (52.0 against 52.1 mm, README): a steadier model at every epoch.
  double weight_average = 0.995;
  /// Stage 1's penetration term (SNUG, HOOD; penetration_term.h): per vertex nearer the body it is worn on than
  /// penetration_clearance_m, the depth it lacks [m], times this weight, added to the loss. 0: none.
  double penetration_weight = 0.0;
  double penetration_clearance_m = 0.002;
  int threads = 2;                    ///< LibTorch intra-op threads
  std::string checkpoint_dir;         ///< checkpoint after every epoch here (empty: none)
  bool resume = false;                ///< continue from checkpoint_dir
};

/// One row of the loss curve.
struct GcnEpochReport {
  int epoch = 0;                      ///< 1-based over both stages
  std::string stage;                  ///< "one_step" | "rollout"
  double train_loss = 0.0;            ///< mean loss over the epoch (kSquared: normalized units; kCharbonnier: m)
  double validation_error_mm = 0.0;   ///< mean vertex error of full rollouts against physics, original garment
  double validation_one_step_mm = 0.0;  ///< the same from the physics state every frame (teacher forcing)
  double learning_rate = 0.0;
  double seconds = 0.0;               ///< since the start (resumed runs add the earlier time)
};

/// Trains on `data` (its training sequences; its validation sequences for the reports) and returns the model.
/// `on_epoch` sees each epoch's row; `on_progress` (done, total iterations) drives a progress line.
GcnModel trainGcn(const GcnDataset& data, const GcnTrainConfig& config,
                  const std::function<void(const GcnEpochReport&)>& on_epoch = {},
                  const std::function<void(long, long)>& on_progress = {});

/// Normalization of a fresh model from the training sequences (feature means and scales, output scale), their
/// held-out blocks left out (GcnSequence::heldOutFrom).
void fitNormalization(const GcnDataset& data, GcnModel& model, double held_out_share = 0.0);

/// The same one-step prediction through LibTorch's graph (the training path), for checking the fused pass:
/// features in (X_shape: 1 x kGcnShapeFeatures; X_history: 1 x gcnHistoryInputs, read with history_lags), delta r
/// out (N x 3) [m].
MatrixX3fR gcnForwardTorch(const GcnModel& model, const MatrixXfR& X_garment, const MatrixXfR& X_joint,
                           const MatrixXfR& X_shape, const MatrixXfR& X_history = MatrixXfR());

}  // namespace gp
