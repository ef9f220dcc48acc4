#pragma once
// The TailorNet-style peer of the GCN (Patel et al. 2020, its high-frequency MLP without the style/size mixture):
// pose and shape -> 1024 -> 1024 -> V x 3 per-vertex offsets of the original garment, here the residual r of
// gcn_features.h (so X = S + R r, the same skinned base as the GCN). Static: it sees one pose, no history.
// LibTorch inside; the header stays free of it.

#include <functional>
#include <memory>
#include <string>

#include "garment_prediction/core/learn/dataset/gcn_dataset.h"

namespace gp {

struct MlpBaselineConfig {
  int hidden = 1024;           ///< both hidden layers (TailorNet: 1024)
  int epochs = 30;
  int batch = 32;              ///< frames per minibatch
  double learning_rate = 1e-3; ///< Adam, halved at 50 % and 75 %
  unsigned seed = 1;
  int threads = 2;
  std::string checkpoint_dir;  ///< checkpoint after every epoch here (empty: none)
  bool resume = false;         ///< continue from checkpoint_dir: what the uninterrupted run would train
};

/// Inputs: SMPL's pose feature (R_j - I for joints 1..23, 207 values: the root's global rotation is left out, as
/// TailorNet does) and the 10 betas.
constexpr int kMlpInputs = kPoseFeatureDim + kNumBetas;

class MlpBaseline {
 public:
  MlpBaseline(MlpBaseline&&) noexcept;
  MlpBaseline& operator=(MlpBaseline&&) noexcept;
  ~MlpBaseline();

  /// Trains on the training sequences of `data` (the original mesh); `on_epoch(epoch, loss, validation_mm)`, after
  /// the epoch's checkpoint. Throws FileError on resume without a checkpoint or with one of another size or garment.
  static MlpBaseline train(const GcnDataset& data, const MlpBaselineConfig& config,
                           const std::function<void(int, double, double)>& on_epoch = {});
  /// LibTorch archive; throws FileError.
  void save(const std::string& path) const;
  static MlpBaseline load(const std::string& path);

  /// The residual r for `pose` (N x 3 [m]) at batch 1.
  void predict(const SmplPose& pose, MatrixX3fR& r_out) const;
  int numVertices() const;
  long numParameters() const;

 private:
  struct Impl;
  explicit MlpBaseline(std::unique_ptr<Impl> impl);
  static void write(const Impl& impl, const std::string& path);
  /// The weights at `path` into `impl` (FileError unless they are an MLP of its sizes and garment).
  static void read(Impl& impl, const std::string& path);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gp
