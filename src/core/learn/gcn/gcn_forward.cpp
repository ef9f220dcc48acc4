#include "garment_prediction/core/learn/gcn/gcn_forward.h"

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"

namespace gp {

namespace {

DenseLayer foldNormalization(const DenseLayer& l, int first_cols, const Eigen::VectorXf& mean,
                             const Eigen::VectorXf& scale) {
  // (x - mean) * scale through W: W' = W diag(scale), b' = b - W' mean, on the layer's first columns.
  DenseLayer f;
  f.W = l.W.leftCols(first_cols) * scale.asDiagonal();
  f.b = l.b - f.W * mean;
  return f;
}

/// The columns of a feature block whose normalization scale is not 0, i.e. those a layer reads.
std::vector<int> liveColumns(const Eigen::VectorXf& scale) {
  std::vector<int> cols;
  for (int k = 0; k < scale.size(); ++k) {
    if (scale[k] != 0.0f) cols.push_back(k);
  }
  return cols;
}

std::vector<int> columnRange(int begin, int end) {
  std::vector<int> cols;
  for (int k = begin; k < end; ++k) cols.push_back(k);
  return cols;
}

/// `first` then `second`, for a layer whose inputs come as two runs.
std::vector<int> concat(std::vector<int> first, const std::vector<int>& second) {
  first.insert(first.end(), second.begin(), second.end());
  return first;
}

}  // namespace

GcnWorkspace::GcnWorkspace(const GcnModel& model) {
  const GcnModelConfig& cfg = model.config;
  const int n = model.table.rows, c = cfg.latent, F = kGcnGarmentFeatures;
  garment_columns = liveColumns(model.garment_scale);
  joint_columns = liveColumns(model.joint_scale);
  const DenseLayer g0 = foldNormalization(model.garment_encoder[0], F, model.garment_mean, model.garment_scale);
  const DenseLayer j0 = foldNormalization(model.joint_encoder[0], kGcnJointFeatures, model.joint_mean, model.joint_scale);
  garment_in = packDense(g0.W, g0.b, garment_columns);
  garment_out = packDense(model.garment_encoder[1].W, model.garment_encoder[1].b, columnRange(0, cfg.encoder_hidden));
  joint_in = packDense(j0.W, j0.b, joint_columns);
  joint_out = packDense(model.joint_encoder[1].W, model.joint_encoder[1].b, columnRange(0, cfg.encoder_hidden));
  // The decoder's first layer: the normalization folded into its own-input columns, the rest as they are.
  const DenseLayer& d0 = model.decoder[0];
  const DenseLayer x0 = foldNormalization(d0, F, model.garment_mean, model.garment_scale);
  MatrixXfR W0 = d0.W;
  W0.leftCols(F) = x0.W;
  decoder_in = packDense(W0, x0.b, concat(garment_columns, columnRange(F, F + 2 * c)));
  decoder_mid = packDense(model.decoder[1].W, model.decoder[1].b, columnRange(0, cfg.decoder_hidden));
  decoder_out = packDense(model.decoder[2].W, model.decoder[2].b, columnRange(0, cfg.decoder_hidden),
                          model.output_scale);
  const int E = cfg.vertex_embedding;
  if (E > 0) {
    embedding_bias = MatrixXfR::Zero(n, decoder_in.padded);
    embedding_bias.leftCols(cfg.decoder_hidden) = model.vertex_embedding * d0.W.rightCols(E).transpose();
  }
  hidden.resize(n + kNumJoints, garment_in.padded);
  code.resize(n + kNumJoints, c);
  aggregate.resize(n, c);
  dec_hidden0.resize(n, decoder_in.padded);
  dec_hidden1.resize(n, decoder_mid.padded);
  pose_input.resize(gcnPoseInputs(cfg));
  pose_hidden.resize(cfg.pose_code > 0 ? model.pose_encoder[0].b.size() : 0);
  pose_code.resize(cfg.pose_code);
  pose_W = d0.W.middleCols(F + 2 * c, cfg.pose_code);
  pose_term.resize(cfg.decoder_hidden);
  decoder_bias = decoder_in.b;
}

void gcnForward(const GcnModel& model, const float* X_garment, const float* X_joint, const float* X_shape,
                const float* X_history, GcnWorkspace& ws, float* delta_r, int threads) {
  const int n = model.table.rows, c = model.config.latent, p = model.table.width;
  const float slope = model.config.leaky_slope;
  const Eigen::Map<const MatrixXfR> Xj(X_joint, kNumJoints, kGcnJointFeatures);
  constexpr int kBlock = 256;
  const int blocks = (n + kBlock - 1) / kBlock;
  // The pose code, once per frame, enters the decoder as a bias shared by every vertex.
  if (model.config.pose_code > 0) {
    for (int j = 0; j < kNumJoints; ++j) {
      ws.pose_input.segment<kGcnJointFeatures>(j * kGcnJointFeatures) =
          (Xj.row(j).transpose() - model.joint_mean).cwiseProduct(model.joint_scale);
    }
    if (model.config.shape_input) {
      ws.pose_input.segment<kGcnShapeFeatures>(kNumJoints * kGcnJointFeatures) =
          (Eigen::Map<const Eigen::Matrix<float, kGcnShapeFeatures, 1>>(X_shape) - model.shape_mean).cwiseProduct(model.shape_scale);
    }
    const int h = gcnHistoryInputs(model.config);
    if (h > 0) {
      ws.pose_input.segment(kNumJoints * kGcnJointFeatures + (model.config.shape_input ? kGcnShapeFeatures : 0), h) =
          (Eigen::Map<const Eigen::VectorXf>(X_history, h) - model.history_mean).cwiseProduct(model.history_scale);
    }
    // Bias first, then the product added in place: "W * x + b" in one expression makes Eigen allocate a temporary.
    ws.pose_hidden = model.pose_encoder[0].b;
    ws.pose_hidden.noalias() += model.pose_encoder[0].W * ws.pose_input;
    ws.pose_hidden = ws.pose_hidden.cwiseMax(slope * ws.pose_hidden);
    ws.pose_code = model.pose_encoder[1].b;
    ws.pose_code.noalias() += model.pose_encoder[1].W * ws.pose_hidden;
    ws.pose_term.noalias() = ws.pose_W * ws.pose_code;
    for (int o = 0; o < ws.pose_term.size(); ++o) ws.decoder_bias[o] = ws.decoder_in.b[o] + ws.pose_term[o];
  }
  const int32_t* table_node = model.table.node.data();
  const float* table_weight = model.table.weight.data();
  const int ld_hidden = ws.garment_in.padded, ld_dec0 = ws.decoder_in.padded, ld_dec1 = ws.decoder_mid.padded;
  const DenseInput garment_x{X_garment, kGcnGarmentFeatures, static_cast<int>(ws.garment_columns.size()),
                             ws.garment_columns.data()};
  const DenseInput joint_x{X_joint, kGcnJointFeatures, static_cast<int>(ws.joint_columns.size()),
                           ws.joint_columns.data()};
  const DenseInput hidden{ws.hidden.data(), ld_hidden, ws.garment_in.outputs};
  // c: the decoder on [own input, own code, aggregate], the pose code and the embedding in its biases.
  const DenseInput decoder_x[3] = {garment_x, {ws.code.data(), c, c}, {ws.aggregate.data(), c, c}};
  const DenseInput dec0{ws.dec_hidden0.data(), ld_dec0, ws.decoder_in.outputs};
  const DenseInput dec1{ws.dec_hidden1.data(), ld_dec1, ws.decoder_mid.outputs};
  const float* embedding_bias = model.config.vertex_embedding > 0 ? ws.embedding_bias.data() : nullptr;
#pragma omp parallel num_threads(std::max(1, threads))
  {
#pragma omp for schedule(static)
    for (int b = 0; b <= blocks; ++b) {
      if (b == blocks) {  // the joints, as one more block (rows n.. of the encoders' outputs)
        const DenseInput joint_hidden{ws.hidden.data() + static_cast<size_t>(n) * ld_hidden, ld_hidden,
                                      ws.joint_in.outputs};
        denseForward(ws.joint_in, &joint_x, 1, 0, kNumJoints, nullptr, nullptr, ws.hidden.row(n).data(), ld_hidden,
                     true, slope);
        denseForward(ws.joint_out, &joint_hidden, 1, 0, kNumJoints, nullptr, nullptr, ws.code.row(n).data(), c,
                     false, slope);
        continue;
      }
      const int r0 = b * kBlock, r1 = std::min(n, r0 + kBlock);
      denseForward(ws.garment_in, &garment_x, 1, r0, r1, nullptr, nullptr, ws.hidden.data(), ld_hidden, true, slope);
      denseForward(ws.garment_out, &hidden, 1, r0, r1, nullptr, nullptr, ws.code.data(), c, false, slope);
    }
#pragma omp for schedule(static)
    for (int b = 0; b < blocks; ++b) {
      const int r0 = b * kBlock, r1 = std::min(n, r0 + kBlock);
      // g: the weighted sum over each vertex's subgraph.
      aggregateSubgraphs(ws.code.data(), c, table_node, table_weight, p, r0, r1, ws.aggregate.data());
      denseForward(ws.decoder_in, decoder_x, 3, r0, r1, ws.decoder_bias.data(), embedding_bias, ws.dec_hidden0.data(),
                   ld_dec0, true, slope);
      denseForward(ws.decoder_mid, &dec0, 1, r0, r1, nullptr, nullptr, ws.dec_hidden1.data(), ld_dec1, true, slope);
      denseForward(ws.decoder_out, &dec1, 1, r0, r1, nullptr, nullptr, delta_r, 3, false, slope);
    }
  }
}

}  // namespace gp
