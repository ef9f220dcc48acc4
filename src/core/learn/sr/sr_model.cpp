#include "garment_prediction/core/learn/sr/sr_model.h"

#include <cmath>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "sr_network.h"

namespace gp {

namespace F = torch::nn::functional;

void validateSrModelConfig(const SrModelConfig& c) {
  if (c.frames < 1 || c.frames % 2 == 0) throw InputError("sr model: frames must be odd and positive (2N + 1)");
  if (c.frames != 1 && c.frames < 3) throw InputError("sr model: frames must be 1 or at least 3");
  if (c.features < 4 || c.features % 4 != 0) throw InputError("sr model: features must be a positive multiple of 4");
  if (c.blocks < 1) throw InputError("sr model: blocks must be at least 1");
  if (c.scale < 2) throw InputError("sr model: scale must be at least 2");
  if (c.attention_reduction < 1 || c.features % c.attention_reduction != 0) {
    throw InputError("sr model: attention_reduction must divide features");
  }
  if (!(c.position_scale_m > 0) || !(c.residual_scale_m > 0)) throw InputError("sr model: scales must be positive");
}

ChannelAttentionImpl::ChannelAttentionImpl(int channels, int reduction) {
  w0 = register_module("w0", nn::Linear(channels, channels / reduction));
  w1 = register_module("w1", nn::Linear(channels / reduction, channels));
}

torch::Tensor ChannelAttentionImpl::forward(const torch::Tensor& x) {
  const torch::Tensor avg = x.mean({2, 3}), mx = std::get<0>(x.flatten(2).max(2));
  const torch::Tensor m = torch::sigmoid(w1(torch::relu(w0(avg))) + w1(torch::relu(w0(mx))));
  return x * m.unsqueeze(2).unsqueeze(3);
}

MsfeBlockImpl::MsfeBlockImpl(const SrModelConfig& c) : msfe(c.msfe), slope(c.leaky_slope), half(c.features / 2) {
  const int C = c.features;
  if (msfe) {
    d2 = register_module("d2", conv(C, C, 3, 2));
    d3 = register_module("d3", conv(C, half, 3, 3));
    fuse2 = register_module("fuse2", conv(half + half, C, 1));
    d4 = register_module("d4", conv(C, half, 3, 4));
    fuse3 = register_module("fuse3", conv(half + half, half, 1));
    fuse = register_module("fuse", conv(half + half + half, C, 1));
    attention = register_module("attention", ChannelAttention(C, c.attention_reduction));
  } else {
    d2 = register_module("d2", conv(C, C, 3, 2));
    d3 = register_module("d3", conv(C, C, 3, 3));
    d4 = register_module("d4", conv(C, C, 3, 4));
  }
}

torch::Tensor MsfeBlockImpl::forward(const torch::Tensor& x) {
  auto act = [this](const torch::Tensor& t) { return F::leaky_relu(t, F::LeakyReLUFuncOptions().negative_slope(slope)); };
  if (!msfe) return x + d4(act(d3(act(d2(x)))));
  const torch::Tensor b1 = act(d2(x));
  const torch::Tensor y1 = b1.narrow(1, 0, half), y2 = b1.narrow(1, half, half);
  const torch::Tensor z = act(fuse2(torch::cat({y2, act(d3(x))}, 1)));
  const torch::Tensor z1 = z.narrow(1, 0, half), z2 = z.narrow(1, half, half);
  const torch::Tensor w = act(fuse3(torch::cat({z2, act(d4(x))}, 1)));
  return x + attention(fuse(torch::cat({y1, z1, w}, 1)));
}

SfpfImpl::SfpfImpl(const SrModelConfig& c) : frames(c.frames), slope(c.leaky_slope) {
  const int C = c.features;
  conv0 = register_module("conv0", conv(3, C, 3));
  down = register_module("down", conv(C, C, 3, 1, 2));
  if (frames > 1) {
    const int triples = frames - 2;
    fuse1a = register_module("fuse1a", conv(3 * C, C, 1));
    fuse1b = register_module("fuse1b", conv(triples * C, C, 1));
    fuse0a = register_module("fuse0a", conv(4 * C, C, 1));
    fuse0b = register_module("fuse0b", conv(triples * C, C, 1));
  } else {
    fuse0a = register_module("fuse0a", conv(2 * C, C, 1));
  }
  out = register_module("out", conv(C, C, 3));
}

torch::Tensor SfpfImpl::forward(const torch::Tensor& x) {
  auto act = [this](const torch::Tensor& t) { return F::leaky_relu(t, F::LeakyReLUFuncOptions().negative_slope(slope)); };
  const int64_t B = x.size(0), n = x.size(3);
  // Every frame through the shared level-0 and level-1 convolutions at once (frames folded into the batch).
  const torch::Tensor l0 = act(conv0(x.reshape({B * frames, 3, n, n})));
  const torch::Tensor l1 = act(down(l0));
  const int64_t C = l0.size(1);
  const torch::Tensor L0 = l0.reshape({B, frames, C, n, n}), L1 = l1.reshape({B, frames, C, l1.size(2), l1.size(3)});
  auto up = [n](const torch::Tensor& t) {
    return F::interpolate(t, F::InterpolateFuncOptions().size(std::vector<int64_t>{n, n}).mode(torch::kBilinear).align_corners(false));
  };
  if (frames == 1) return act(out(act(fuse0a(torch::cat({L0.select(1, 0), up(L1.select(1, 0))}, 1)))));
  // Level 1 first: each three consecutive frames fused, then the fused ones together.
  std::vector<torch::Tensor> g1, g0;
  for (int k = 1; k + 1 < frames; ++k) g1.push_back(act(fuse1a(L1.narrow(1, k - 1, 3).flatten(1, 2))));
  const torch::Tensor h1 = up(act(fuse1b(torch::cat(g1, 1))));
  // Level 0: each triple with the upsampled level-1 fusion.
  for (int k = 1; k + 1 < frames; ++k) g0.push_back(act(fuse0a(torch::cat({L0.narrow(1, k - 1, 3).flatten(1, 2), h1}, 1))));
  return act(out(act(fuse0b(torch::cat(g0, 1)))));
}

SrNetImpl::SrNetImpl(const SrModelConfig& c) : config(c) {
  sfpf = register_module("sfpf", Sfpf(c));
  for (int b = 0; b < c.blocks; ++b) blocks.push_back(register_module("block" + std::to_string(b), MsfeBlock(c)));
  gather = register_module("gather", conv(c.blocks * c.features, c.features, 1));
  to_subpixels = register_module("to_subpixels", conv(c.features, 3 * c.scale * c.scale, 3));
}

torch::Tensor SrNetImpl::forward(const torch::Tensor& frames) {
  const int ref = config.causal ? config.frames - 1 : config.frames / 2;
  const int64_t n = frames.size(3), N = n * config.scale;
  const torch::Tensor reference = frames.select(1, ref);                    // B x 3 x n x n [m]
  const torch::Tensor mean = reference.mean({2, 3}, true);                  // B x 3 x 1 x 1
  const torch::Tensor x = (frames - mean.unsqueeze(1)) / config.position_scale_m;
  torch::Tensor h = sfpf(x);
  std::vector<torch::Tensor> outs;
  for (auto& b : blocks) {
    h = b(h);
    outs.push_back(h);
  }
  const torch::Tensor g = F::leaky_relu(gather(torch::cat(outs, 1)), F::LeakyReLUFuncOptions().negative_slope(config.leaky_slope));
  const torch::Tensor residual = F::pixel_shuffle(to_subpixels(g), config.scale) * config.residual_scale_m;
  // Pixel (r, c) of an image sits at uv = c / (n - 1): corners aligned.
  auto options = F::InterpolateFuncOptions().size(std::vector<int64_t>{N, N}).align_corners(true);
  const torch::Tensor base = config.bicubic_base ? F::interpolate(reference, options.mode(torch::kBicubic))
                                                 : F::interpolate(reference, options.mode(torch::kBilinear));
  return base + residual;
}

SrModel::SrModel(const SrModelConfig& config, int coarse_side, std::unique_ptr<Impl> impl)
    : config_(config), coarse_side_(coarse_side), impl_(std::move(impl)) {}

SrModel::SrModel(const SrModelConfig& config, int coarse_side, unsigned seed) : config_(config), coarse_side_(coarse_side) {
  validateSrModelConfig(config_);
  if (coarse_side < 4) throw InputError("sr model: the coarse image side must be at least 4");
  torch::manual_seed(seed);
  impl_ = std::make_unique<Impl>(config_);
}

SrModel::SrModel(SrModel&&) noexcept = default;
SrModel& SrModel::operator=(SrModel&&) noexcept = default;
SrModel::~SrModel() = default;

long SrModel::numParameters() const {
  long n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

void SrModel::predict(const std::vector<const std::vector<float>*>& window, std::vector<float>& fine, int threads) const {
  if (static_cast<int>(window.size()) != config_.frames) {
    throw InputError("sr model: expected a window of " + std::to_string(config_.frames) + " frames, got " +
                     std::to_string(window.size()));
  }
  const int n = coarse_side_, m = 3 * n * n;
  c10::InferenceMode guard;
  if (threads > 0 && torch::get_num_threads() != threads) torch::set_num_threads(threads);
  torch::Tensor x = torch::empty({1, config_.frames, 3, n, n});
  float* p = x.data_ptr<float>();
  for (int f = 0; f < config_.frames; ++f) {
    if (!window[f] || static_cast<int>(window[f]->size()) != m) {
      throw InputError("sr model: frame " + std::to_string(f) + " is not a 3 x " + std::to_string(n) + " x " +
                       std::to_string(n) + " image");
    }
    std::copy(window[f]->begin(), window[f]->end(), p + f * m);
  }
  const torch::Tensor y = impl_->net->forward(x).contiguous();
  fine.assign(y.data_ptr<float>(), y.data_ptr<float>() + y.numel());
}

void upsampleBicubic(const std::vector<float>& coarse, int n, int scale, std::vector<float>& fine) {
  if (n < 2 || scale < 1 || static_cast<int>(coarse.size()) != 3 * n * n) throw InputError("bicubic: not a 3 x n x n image");
  c10::InferenceMode guard;
  const torch::Tensor x = torch::from_blob(const_cast<float*>(coarse.data()), {1, 3, n, n}, torch::kFloat);
  const int64_t N = static_cast<int64_t>(n) * scale;
  const torch::Tensor y = F::interpolate(
      x, F::InterpolateFuncOptions().size(std::vector<int64_t>{N, N}).mode(torch::kBicubic).align_corners(true)).contiguous();
  fine.assign(y.data_ptr<float>(), y.data_ptr<float>() + y.numel());
}

void SrModel::save(const std::string& path) const {
  H5Writer out(path);
  for (const auto& item : impl_->net->named_parameters()) {
    const torch::Tensor t = item.value().detach().contiguous().to(torch::kFloat);
    std::vector<size_t> dims(t.sizes().begin(), t.sizes().end());
    out.writeFloats(item.key(), t.data_ptr<float>(), dims);
  }
  out.setAttribute("version", kSrModelVersion);
  out.setAttribute("frames", config_.frames);
  out.setAttribute("features", config_.features);
  out.setAttribute("blocks", config_.blocks);
  out.setAttribute("scale", config_.scale);
  out.setAttribute("msfe", config_.msfe ? 1.0 : 0.0);
  out.setAttribute("causal", config_.causal ? 1.0 : 0.0);
  out.setAttribute("bicubic_base", config_.bicubic_base ? 1.0 : 0.0);
  out.setAttribute("attention_reduction", config_.attention_reduction);
  out.setAttribute("leaky_slope", config_.leaky_slope);
  out.setAttribute("position_scale_m", config_.position_scale_m);
  out.setAttribute("residual_scale_m", config_.residual_scale_m);
  out.setAttribute("coarse_side", coarse_side_);
  for (const auto& [k, v] : notes) out.setAttribute("note_" + k, v);
  out.commit();
}

SrModel SrModel::load(const std::string& path) {
  H5Reader in(path);
  auto number = [&](const std::string& key) {
    const std::string v = in.attribute(key);
    if (v.empty()) throw FileError(path + ": attribute '" + key + "' is missing (not an SR model file?)");
    try {
      return std::stod(v);
    } catch (const std::exception&) {
      throw FileError(path + ": attribute '" + key + "' is not a number");
    }
  };
  if (static_cast<int>(number("version")) != kSrModelVersion) throw FileError(path + ": unknown SR model version");
  SrModelConfig c;
  c.frames = static_cast<int>(number("frames"));
  c.features = static_cast<int>(number("features"));
  c.blocks = static_cast<int>(number("blocks"));
  c.scale = static_cast<int>(number("scale"));
  c.msfe = number("msfe") != 0.0;
  c.causal = number("causal") != 0.0;
  c.bicubic_base = !in.attribute("bicubic_base").empty() ? number("bicubic_base") != 0.0 : true;  // older files: bicubic
  c.attention_reduction = static_cast<int>(number("attention_reduction"));
  c.leaky_slope = static_cast<float>(number("leaky_slope"));
  c.position_scale_m = number("position_scale_m");
  c.residual_scale_m = number("residual_scale_m");
  const int side = static_cast<int>(number("coarse_side"));
  try {
    validateSrModelConfig(c);
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  if (side < 4 || side > 4096) throw FileError(path + ": coarse_side out of range");
  // The network is allocated from these before its weights are read: a file may not ask for more than any
  // shipped or trainable model uses.
  if (c.frames > 15 || c.features > 512 || c.blocks > 64 || c.scale > 16) {
    throw FileError(path + ": frames, features, blocks or scale beyond 15 / 512 / 64 / 16");
  }
  auto impl = std::make_unique<Impl>(c);
  {
    torch::NoGradGuard no_grad;
    for (auto& item : impl->net->named_parameters()) {
      std::vector<size_t> dims(item.value().sizes().begin(), item.value().sizes().end());
      const H5Array a = in.read(item.key(), dims);  // throws naming the dataset if absent or misshaped
      std::vector<float> values(a.values.begin(), a.values.end());
      for (float v : values) {
        if (!std::isfinite(v)) throw FileError(path + ": parameter '" + item.key() + "' is not finite");
      }
      item.value().copy_(torch::from_blob(values.data(), item.value().sizes(), torch::kFloat));
    }
  }
  impl->net->eval();
  SrModel model(c, side, std::move(impl));
  for (const char* key : {"scene", "dataset", "seed", "command", "validation_error_mm", "train_seconds", "coarse_grid",
                          "fine_grid", "coarse_substeps", "bicubic_error_mm"}) {
    const std::string v = in.attribute(std::string("note_") + key);
    if (!v.empty()) model.notes[key] = v;
  }
  return model;
}

}  // namespace gp
