#pragma once
// The geometry-image super-resolution network (paper sec. 3.6, Fig. 4-6), its file and its inference. LibTorch
// stays in the sources (src/core/learn/sr/sr_network.h); this header is what a node or the CLI sees.
//
// Input: `frames` coarse geometry images (3 x n x n [m], geometry_image.h) of consecutive frames; output: the fine
// image (3 x sn x sn [m], s = scale) of the centre frame, or, in the causal mode, of the newest one (no lag).
//   SFPF (progressive fusion): a shared 3x3 convolution per frame (level 0) and a stride-2 one (level 1); at each
//     level every three consecutive frames are fused by a 1x1 convolution and the results fused again, level 1
//     first, upsampled and fused into level 0 (one frame: the two levels of that frame alone, the ablation).
//   MSFE blocks: parallel dilated 3x3 convolutions (dilations 2, 3, 4), the first branch split in two channel
//     groups, one kept and one fused (1x1) with the next branch; the three fused by a 1x1 convolution, CBAM channel
//     attention (eq. 15), and a local residual. Ablation: three plain dilated convolutions and the residual.
//   Reconstruction: every block's output concatenated, 1x1, a 3x3 convolution to 3 s^2 channels and sub-pixel
//     upsampling (pixel shuffle), added to the upsampled reference frame (global residual): bilinear by default,
//     since the fine truth tracks the coarse surface linearly interpolated (sr_dataset.h), which bicubic
//     interpolation misses by more than the coarse mesh itself does (docs/bench/sr_flag.csv); bicubic as an option.
// Leaky ReLU after every convolution but the last ones of a path. Positions enter relative to the reference frame's
// mean over the image, divided by position_scale_m; the residual leaves multiplied by residual_scale_m.
//
// File (HDF5, written by gp train-sr): every parameter under its module path ("sfpf.conv0.weight", ...), with
// attributes version, the config, scale factors, the scene, the coarse and fine grids the model was trained for, the
// coarse simulation's substeps, and training notes.

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gp {

constexpr int kSrModelVersion = 1;

struct SrModelConfig {
  int frames = 5;              ///< 2N + 1 input frames; 1 is the single-frame ablation (no SFPF fusion)
  int features = 32;           ///< C, channels through the network
  int blocks = 4;              ///< MSFE blocks (the paper: 6)
  int scale = 4;               ///< sub-pixel factor: fine side = scale x coarse side
  bool msfe = true;            ///< false: plain dilated convolutions (the ablation)
  bool causal = false;         ///< predict the newest frame of the window instead of the centre
  bool bicubic_base = false;   ///< the global residual over bicubic instead of bilinear upsampling
  int attention_reduction = 4; ///< r of the channel attention
  float leaky_slope = 0.1f;
  double position_scale_m = 0.5;    ///< input positions [m] / this
  double residual_scale_m = 0.01;   ///< network output x this = residual [m]
};

/// Throws InputError naming the field.
void validateSrModelConfig(const SrModelConfig& config);

class SrModel {
 public:
  /// Fresh weights (LibTorch's default initialization, seeded).
  SrModel(const SrModelConfig& config, int coarse_side, unsigned seed);
  /// Reads a model file. Throws FileError naming the file and what is wrong (missing or misshaped parameter,
  /// unknown version, bad config).
  static SrModel load(const std::string& path);
  /// Writes atomically.
  void save(const std::string& path) const;

  SrModel(SrModel&&) noexcept;
  SrModel& operator=(SrModel&&) noexcept;
  ~SrModel();

  const SrModelConfig& config() const { return config_; }
  int coarseSide() const { return coarse_side_; }
  int fineSide() const { return coarse_side_ * config_.scale; }
  /// Index, within the window, of the frame the output belongs to (the centre, or the newest when causal).
  int referenceFrame() const { return config_.causal ? config_.frames - 1 : config_.frames / 2; }
  long numParameters() const;

  /// window: config.frames coarse images, oldest first (3 x n x n floats each [m]); fine: the output image
  /// (3 x sn x sn [m], resized). Under LibTorch's inference mode on `threads` intra-op threads. Throws InputError
  /// on a wrong window size or image size.
  void predict(const std::vector<const std::vector<float>*>& window, std::vector<float>& fine, int threads = 1) const;

  std::map<std::string, std::string> notes;  ///< provenance and figures (seed, dataset, validation error), attributes

  struct Impl;  ///< the LibTorch module (sr_network.h), for the trainer
  Impl& impl() const { return *impl_; }

 private:
  SrModel(const SrModelConfig& config, int coarse_side, std::unique_ptr<Impl> impl);
  SrModelConfig config_;
  int coarse_side_ = 0;
  std::unique_ptr<Impl> impl_;
};

/// The bicubic upsampling of a coarse image (3 x n x n) to 3 x sn x sn, corners aligned: the network's base and
/// the bicubic baseline.
void upsampleBicubic(const std::vector<float>& coarse, int n, int scale, std::vector<float>& fine);

}  // namespace gp
