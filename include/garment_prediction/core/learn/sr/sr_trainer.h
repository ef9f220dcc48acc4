#pragma once
// Training and evaluating the super-resolution network (paper sec. 4.2.2) on an SR dataset (sr_dataset.h): the
// coarse runs' geometry images in, the tracking fine runs' images as targets, windows of config.frames consecutive
// frames drawn at random from the training sequences, Charbonnier loss (eq. 16, eps 1e-3, on the per-pixel
// residual in units of residual_scale_m), Adam from the learning rate, halved at 50, 75 and 90 % of the iterations
// (the paper's halving steps, placed for a run of this length). Validation after every epoch: the mean vertex
// error [mm] of the predicted fine mesh against the fine physics over the validation sequences.

#include <functional>
#include <string>
#include <vector>

#include "garment_prediction/core/learn/dataset/sr_dataset.h"
#include "garment_prediction/core/learn/sr/sr_model.h"

namespace gp {

/// One sequence's images (3 x n x n floats per frame, geometry_image.h).
struct SrSequenceImages {
  std::string name;
  bool validation = false;
  std::vector<std::vector<float>> coarse, fine, fine_free;  ///< fine_free: validation entries only
};

struct SrData {
  std::string dir, scene;
  SrDatasetConfig config;
  MatrixX3iR coarse_faces, fine_faces;  ///< the grid meshes (the images' pixels are their vertices)
  std::vector<SrSequenceImages> sequences;
};

/// Loads a dataset directory (plan.yaml and the pairs). The grids must be their own images: fine_grid is a
/// multiple of coarse_grid. Throws FileError naming a missing or mismatched file.
SrData loadSrData(const std::string& dir);

struct SrTrainConfig {
  SrModelConfig model;
  unsigned seed = 1;
  int epochs = 10;
  int iterations_per_epoch = 400;
  int batch = 16;
  double learning_rate = 1e-4;
  int threads = 2;                 ///< LibTorch intra-op threads
  int validation_stride = 3;       ///< validate on every k-th frame (all frames: 1)
  std::string checkpoint_dir;      ///< checkpoint after every epoch here (empty: none)
  bool resume = false;             ///< continue from checkpoint_dir
};

struct SrEpochReport {
  int epoch = 0;
  double train_loss = 0.0;           ///< mean Charbonnier loss over the epoch
  double validation_error_mm = 0.0;  ///< mean vertex error against fine physics
  double validation_max_mm = 0.0;
  double learning_rate = 0.0;
  double seconds = 0.0;              ///< since the start (resumed runs add the earlier time)
};

SrModel trainSr(const SrData& data, const SrTrainConfig& config,
                const std::function<void(const SrEpochReport&)>& on_epoch = {},
                const std::function<void(long, long)>& on_progress = {});

/// Mean and max per-vertex distance [mm] between fine images (each pixel a vertex), over all pixels of all pairs.
struct ImageErrors {
  double mean_mm = 0.0, max_mm = 0.0;
  long pixels = 0;
  void add(const std::vector<float>& a, const std::vector<float>& b);
};

/// The frames of a sequence of T frames a model with this window predicts: the reference frame index of every full
/// window (centre: [N, T - 1 - N]; causal: [2N, T - 1]).
std::vector<int> predictedFrames(const SrModelConfig& config, int num_frames, int stride = 1);

/// The window of coarse images whose output is frame t (oldest first).
std::vector<const std::vector<float>*> windowFor(const SrModelConfig& config, const std::vector<std::vector<float>>& coarse,
                                                 int t);

}  // namespace gp
