#pragma once
// The nearest-neighbour oracle of gp eval's decomposition (docs/gcn.md, "Where the error comes from"): each frame is
// given the residual r (the cloth's offset from the skinned garment in each vertex's frame, gcn_features.h) of the
// training frame nearest to it by joint positions, on the same body. It memorises the training motions and
// generalises nothing: what a per-frame model of the pose could reach on this data by recall alone.

#include <string>
#include <vector>

#include "garment_prediction/core/learn/dataset/gcn_dataset.h"

namespace gp {

class NearestFrameOracle {
 public:
  /// Keeps the scored frames (from the first motion frame) of a training sequence: its joints (descriptor()), the
  /// body's betas, and the residual.
  void add(const GcnSequence& training);

  /// The garment at `frame` (its skinned garment, frames and joints; N x 3 [m] into X_out): S + R r of the training
  /// frame nearest by joint positions among those of the nearest training body by betas (the same body when the
  /// frame's is a training shape). Throws InputError before any add().
  void predict(const BodyFrame& frame, MatrixX3fR& X_out) const;

  int numFrames() const { return static_cast<int>(residual_.size()); }

 private:
  /// The joints of a frame relative to its pelvis, turned to face +z (the root's placement and heading removed,
  /// its tilt kept: the cloth hangs by gravity).
  static Eigen::VectorXf descriptor(const BodyFrame& frame);

  std::vector<Eigen::VectorXf> joints_;    ///< per kept frame: descriptor()
  std::vector<int> body_;                  ///< per kept frame: index into betas_
  std::vector<MatrixX3fR> residual_;       ///< per kept frame: N x 3 [m]
  std::vector<Eigen::Matrix<float, kNumBetas, 1>> betas_;  ///< the training bodies
};

/// The oracle of the training sequences of the dataset at `dir`, read one at a time on the mesh of `data` (the
/// original garment: gp eval's scored mesh; `data` must be single-precision). Throws FileError if the plan has no
/// training sequence.
NearestFrameOracle loadNearestFrameOracle(const std::string& dir, const GcnDataset& data,
                                          const MultiPrecisionSequence& division);

}  // namespace gp
