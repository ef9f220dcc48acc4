#pragma once
// The streaming side of super-resolution (what cloth_sr_node holds): coarse frames in, one at a time, fine meshes out.
// Keeps the window of the model's last `frames` coarse geometry images; once it is full, every new frame predicts the
// fine mesh of the window's reference frame (the centre, frames / 2 frames back; the newest when causal), which
// carries that frame's stamp. The window restarts on a change of the coarse mesh (vertex count or faces), a gap in
// the stamps, or stamps going backwards; a frame with non-finite positions is rejected. In every case the last
// good fine mesh is kept and the reason is returned.
//
// A coarse mesh of side^2 vertices with makeGrid's faces is its own image; any other mesh with one boundary is
// parameterized onto the square once, on its first frame (square_parameterization.h).

#include <cstdint>
#include <string>
#include <vector>

#include "garment_prediction/core/learn/sr/geometry_image.h"
#include "garment_prediction/core/learn/sr/sr_model.h"

namespace gp {

struct SrPredictorConfig {
  int threads = 1;                  ///< LibTorch intra-op threads (a second did not help at 32 x 32, design.md)
  double max_gap_s = 0.25;          ///< a longer gap between stamps restarts the window [s], > 0
  FeatureSmoothingConfig smoothing{0, 0.004};  ///< feature-preserving smoothing of the output (0 passes: none)
};

/// Time spent on the last prediction, per stage [ms].
struct SrTimings {
  double sampling_ms = 0.0, prediction_ms = 0.0, reconstruction_ms = 0.0;
};

class SrPredictor {
 public:
  enum class Outcome {
    kPredicted,   ///< a new fine mesh
    kFilling,     ///< the window is not full yet (after a start or a restart)
    kRestarted,   ///< the window restarted (the reason says why); filling again
    kRejected,    ///< the frame was not used (the reason says why)
    kWindowed,    ///< the window is full but `predict` was false (nobody wants the output)
  };

  SrPredictor(SrModel model, const SrPredictorConfig& config);

  /// Takes one coarse frame: V (#V x 3 [m]) on faces F, stamped stamp_ns [ns] (integer, so a caller gets its own
  /// stamp back exactly), and predicts unless `predict` is false. `reason` (if given) names what a restart or
  /// rejection was about. After the first frames, nothing is allocated here but LibTorch's tensors.
  Outcome push(const MatrixX3fR& V, const MatrixX3iR& F, int64_t stamp_ns, std::string* reason = nullptr,
               bool predict = true);

  bool hasOutput() const { return has_output_; }
  const MatrixX3fR& fineVertices() const { return fine_V_; }  ///< fineSide()^2 x 3 [m]
  const MatrixX3iR& fineFaces() const { return fine_F_; }
  int64_t fineStampNs() const { return fine_stamp_ns_; }      ///< the stamp of the frame the output belongs to [ns]
  const SrTimings& timings() const { return timings_; }
  const SrModel& model() const { return model_; }
  int windowSize() const { return count_; }
  /// The stretch of the parameterization in use (1 for a grid mesh).
  double parameterizationStretch() const { return stretch_; }

 private:
  void rebuildSampler(const MatrixX3fR& V, const MatrixX3iR& F);

  SrModel model_;
  SrPredictorConfig config_;
  GeometryImageSampler sampler_;
  FeatureSmoother smoother_;
  uint64_t topology_ = 0;
  int num_vertices_ = -1;
  double stretch_ = 1.0;
  struct Frame {
    std::vector<float> image;
    int64_t stamp_ns = 0;
  };
  /// The window as a ring of model().config().frames slots, images reused: frame k (0 oldest) is
  /// window_[(head_ + k) % size].
  std::vector<Frame> window_;
  int head_ = 0, count_ = 0;
  const Frame& frameAt(int k) const { return window_[(head_ + k) % window_.size()]; }
  std::vector<const std::vector<float>*> images_;
  std::vector<float> fine_image_;
  MatrixX3fR fine_V_, out_;
  MatrixX3iR fine_F_;
  int64_t fine_stamp_ns_ = 0;
  bool has_output_ = false;
  SrTimings timings_;
};

}  // namespace gp
