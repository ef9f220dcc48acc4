#pragma once
// The GCN's fused forward pass (paper sec. 4): its packed layers and scratch made once for a model, then a pass per
// frame that allocates nothing.

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/learn/gcn/packed_dense.h"

namespace gp {

/// The fused pass's layers and scratch, made once for a model (no allocation per call). The layers are packed
/// (packed_dense.h) with the input normalization and the output scale folded in; garment and joint features whose
/// scale is 0 (never varied in training, or the state of a model without state_input) are not read; the vertex
/// embedding's part of the decoder is a constant per row, computed here.
struct GcnWorkspace {
  explicit GcnWorkspace(const GcnModel& model);
  std::vector<int> garment_columns, joint_columns;  ///< the feature columns read
  PackedDense garment_in, garment_out, joint_in, joint_out;  ///< the encoders
  PackedDense decoder_in, decoder_mid, decoder_out;  ///< [own input, own code, aggregate] -> ... -> 3 [m]
  MatrixXfR embedding_bias;  ///< N x decoder_in.padded: each row's embedding through the decoder's first layer
  MatrixXfR hidden;          ///< (N + 24) x garment_in.padded
  MatrixXfR code;            ///< (N + 24) x latent: encoder outputs, garment rows then joints
  MatrixXfR aggregate;       ///< N x latent
  MatrixXfR dec_hidden0, dec_hidden1;  ///< N x decoder padded width
  MatrixXfR pose_W;          ///< the decoder's first-layer columns of the pose code
  Eigen::VectorXf pose_input, pose_hidden, pose_code, pose_term;  ///< per frame
  std::vector<float> decoder_bias;  ///< per frame: decoder_in's bias plus the pose code's term (padded)
};

/// The fused forward pass: X_garment (N x kGcnGarmentFeatures, raw, row-major), X_joint (24 x kGcnJointFeatures),
/// X_shape (kGcnShapeFeatures: the betas at t+1, BodyFrame::betas; read only with config.shape_input), X_history
/// (gcnHistoryInputs: historyFeatures at t+1; read only with config.history_lags, may be null without) -> the output
/// (N x 3) [m]: delta r, or r(t+1) (config.delta_output), on `threads` threads (OpenMP, rows split in blocks).
/// Allocates nothing.
void gcnForward(const GcnModel& model, const float* X_garment, const float* X_joint, const float* X_shape,
                const float* X_history, GcnWorkspace& ws, float* delta_r, int threads);

}  // namespace gp
