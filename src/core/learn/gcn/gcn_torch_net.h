#pragma once
// Internal to the GCN trainer (gcn_trainer.cpp): the network of gcn_model.h as a LibTorch module, the fused
// subgraph aggregation as an autograd function, and the weights between the two forms. LibTorch only here and in
// the trainer's source.

#include <torch/torch.h>

#include "garment_prediction/core/learn/gcn/gcn_model.h"

namespace gp {

/// The fused aggregation (subgraph_aggregation.h) of `code` (rows x C) over the table `node` / `weight` (rows x p),
/// differentiable in `code`: forward over the table rows, backward over the transposed table (channels split
/// between threads, so no two threads add into the same value).
torch::Tensor subgraphAggregate(const torch::Tensor& code, const torch::Tensor& node, const torch::Tensor& weight);

inline torch::Tensor leaky(const torch::Tensor& x, float slope) { return torch::leaky_relu(x, slope); }

/// The network of gcn_model.h in LibTorch, on normalized inputs and outputs.
struct GcnNetImpl : torch::nn::Module {
  GcnNetImpl(const GcnModelConfig& c, int64_t vertices) : config(c) {
    ge0 = register_module("ge0", torch::nn::Linear(kGcnGarmentFeatures, c.encoder_hidden));
    ge1 = register_module("ge1", torch::nn::Linear(c.encoder_hidden, c.latent));
    je0 = register_module("je0", torch::nn::Linear(kGcnJointFeatures, c.encoder_hidden));
    je1 = register_module("je1", torch::nn::Linear(c.encoder_hidden, c.latent));
    if (c.pose_code > 0) {
      pe0 = register_module("pe0", torch::nn::Linear(gcnPoseInputs(c), 64));
      pe1 = register_module("pe1", torch::nn::Linear(64, c.pose_code));
    }
    d0 = register_module("d0", torch::nn::Linear(kGcnGarmentFeatures + 2 * c.latent + c.pose_code + c.vertex_embedding,
                                                 c.decoder_hidden));
    if (c.vertex_embedding > 0) embedding = register_parameter("embedding", torch::zeros({vertices, c.vertex_embedding}));
    d1 = register_module("d1", torch::nn::Linear(c.decoder_hidden, c.decoder_hidden));
    d2 = register_module("d2", torch::nn::Linear(c.decoder_hidden, 3));
  }

  /// Codes of F frames' nodes, frame f at rows f (N + 24) + [0, N) (garment) and + N + j (joints).
  torch::Tensor encode(const torch::Tensor& Xg, const torch::Tensor& Xj, int64_t frames) {
    const float s = config.leaky_slope;
    const torch::Tensor g = ge1(leaky(ge0(Xg), s)).view({frames, -1, config.latent});
    const torch::Tensor j = je1(leaky(je0(Xj), s)).view({frames, kNumJoints, config.latent});
    return torch::cat({g, j}, 1).view({-1, config.latent});
  }

  /// Per-frame pose codes (frames x G) from the normalized joint features (frames 24 x 12), shape features
  /// (frames x 10, read with shape_input) and recent-motion features (frames x H, read with history_lags); empty
  /// without a pose code.
  torch::Tensor poseCode(const torch::Tensor& Xj, const torch::Tensor& Xs, const torch::Tensor& Xh, int64_t frames) {
    if (config.pose_code == 0) return torch::Tensor();
    torch::Tensor in = Xj.reshape({frames, kNumJoints * kGcnJointFeatures});
    if (config.shape_input) in = torch::cat({in, Xs}, 1);
    if (!config.history_lags.empty()) in = torch::cat({in, Xh}, 1);
    return pe1(leaky(pe0(in), config.leaky_slope));
  }

  /// `pose` holds each row's frame's pose code (rows x G), or is undefined without; `vertex` each row's garment
  /// vertex (its embedding's row).
  torch::Tensor decode(const torch::Tensor& x, const torch::Tensor& code, const torch::Tensor& aggregate,
                       const torch::Tensor& pose, const torch::Tensor& vertex) {
    const float s = config.leaky_slope;
    std::vector<torch::Tensor> in = {x, code, aggregate};
    if (pose.defined()) in.push_back(pose);
    if (config.vertex_embedding > 0) in.push_back(embedding.index_select(0, vertex));
    return d2(leaky(d1(leaky(d0(torch::cat(in, 1)), s)), s));
  }

  GcnModelConfig config;
  torch::Tensor embedding;  ///< N x E, or undefined
  torch::nn::Linear ge0{nullptr}, ge1{nullptr}, je0{nullptr}, je1{nullptr}, pe0{nullptr}, pe1{nullptr}, d0{nullptr},
      d1{nullptr}, d2{nullptr};
};
TORCH_MODULE(GcnNet);


/// The model's layers into the network's, and back.
void loadWeights(GcnNet& net, const GcnModel& model);
void storeWeights(GcnNet& net, GcnModel& model);

}  // namespace gp
