#pragma once
// Internal to the GCN trainer (gcn_trainer.cpp): the noise put on the state input r(t), r(t-1) of a model that feeds
// on its own state. Per vertex and axis, Gaussian noise of std iid_m on each of the two frames (MeshGraphNets' input
// noise, about the one-step error). A rollout drifts otherwise: a whole sleeve off by centimetres, smooth over the
// garment, the same in r(t) and r(t-1); noise per vertex is filtered out by the subgraph aggregation and does not
// teach the model to pull such a drift back. So, with smooth_m > 0, both frames also get one smooth field: `blobs`
// random garment vertices, each with a Gaussian offset of std smooth_m per axis, spread over the rest garment with
// the weight exp(-d^2 / (2 radius_m^2)) of the rest distance d and summed.

#include <random>
#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct StateNoiseConfig {
  double iid_m = 1e-3;      ///< std per vertex, axis and frame [m]
  double smooth_m = 0.0;    ///< std of each blob's offset per axis [m] (0: no smooth field)
  double radius_m = 0.15;   ///< a blob's spread on the rest garment [m], > 0
  int blobs = 8;            ///< blobs per field, >= 1
};

class StateNoise {
 public:
  /// `rest`: the model's garment at rest (its vertices are the state's rows), outliving the noise. Throws
  /// InputError on a config out of range.
  StateNoise(const MatrixX3dR& rest, const StateNoiseConfig& config);

  /// Adds the noise to `cur` (r(t)) and `prev` (r(t-1)), both #rest x 3. Without a smooth field it draws from
  /// `rng` exactly as one std::normal_distribution of std iid_m, made with the StateNoise, drawn for each element of
  /// cur, then of prev, in row-major order.
  void add(std::mt19937& rng, MatrixX3fR& cur, MatrixX3fR& prev);

 private:
  const MatrixX3dR& rest_;
  StateNoiseConfig config_;
  std::normal_distribution<float> iid_;
};

}  // namespace gp
