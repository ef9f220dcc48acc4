#pragma once
// The super-resolution network as LibTorch modules (sr_model.h describes it); shared by sr_model.cpp and
// sr_trainer.cpp, kept out of the public headers so that only these two sources compile LibTorch.

#include <vector>

#include <torch/torch.h>

#include "garment_prediction/core/learn/sr/sr_model.h"

namespace gp {

namespace nn = torch::nn;

inline nn::Conv2d conv(int in, int out, int kernel, int dilation = 1, int stride = 1) {
  return nn::Conv2d(nn::Conv2dOptions(in, out, kernel).padding(dilation * (kernel / 2)).dilation(dilation).stride(stride));
}

/// CBAM channel attention (eq. 15): sigmoid(W1 relu(W0 avg(F)) + W1 relu(W0 max(F))) * F.
struct ChannelAttentionImpl : nn::Module {
  ChannelAttentionImpl(int channels, int reduction);
  torch::Tensor forward(const torch::Tensor& x);
  nn::Linear w0{nullptr}, w1{nullptr};
};
TORCH_MODULE(ChannelAttention);

/// One MSFE block (or its plain-dilated ablation) with its local residual.
struct MsfeBlockImpl : nn::Module {
  MsfeBlockImpl(const SrModelConfig& c);
  torch::Tensor forward(const torch::Tensor& x);
  bool msfe;
  float slope;
  int half;
  nn::Conv2d d2{nullptr}, d3{nullptr}, d4{nullptr}, fuse2{nullptr}, fuse3{nullptr}, fuse{nullptr};
  ChannelAttention attention{nullptr};
};
TORCH_MODULE(MsfeBlock);

/// SFPF: frames (B x F x 3 x n x n, normalized) -> fused features (B x C x n x n).
struct SfpfImpl : nn::Module {
  SfpfImpl(const SrModelConfig& c);
  torch::Tensor forward(const torch::Tensor& frames);
  int frames;
  float slope;
  nn::Conv2d conv0{nullptr}, down{nullptr}, fuse1a{nullptr}, fuse1b{nullptr}, fuse0a{nullptr}, fuse0b{nullptr},
      out{nullptr};
};
TORCH_MODULE(Sfpf);

struct SrNetImpl : nn::Module {
  SrNetImpl(const SrModelConfig& c);
  /// frames: B x F x 3 x n x n [m]. Returns B x 3 x sn x sn [m].
  torch::Tensor forward(const torch::Tensor& frames);
  SrModelConfig config;
  Sfpf sfpf{nullptr};
  std::vector<MsfeBlock> blocks;
  nn::Conv2d gather{nullptr}, to_subpixels{nullptr};
};
TORCH_MODULE(SrNet);

struct SrModel::Impl {
  explicit Impl(const SrModelConfig& c) : net(c) {}
  SrNet net;
};

}  // namespace gp
