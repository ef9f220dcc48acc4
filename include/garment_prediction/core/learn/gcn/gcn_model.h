#pragma once
// The subgraph GCN's weights, its file, and its fused forward pass (paper eq. 12): per node an encoder (garment
// vertices and joints have their own), the aggregation g over each vertex's sampled subgraph (a weighted sum over
// the fixed-width table of subgraph_sampler.h), and the update c, a decoder of [own input, own code, aggregate,
// pose code, own learned embedding] that outputs the change of the residual r (gcn_features.h) from t to t+1.
// The pose code is our addition to the paper: all 24 joints' features through a small MLP, once per frame, given to
// every vertex; with shape_input the body's betas join its input, so one model dresses several bodies (a single
// shape-0 model beat the two-shape one by 12 mm on shape 0 without them: README). A subgraph of p nodes (the
// paper's 145; the shipped models use 64) spans a few rings of the mesh and a few joints; a shirt slides as a whole
// with the pose (physics shows 10 cm of it), which a static per-pose peer (TailorNet's MLP) captures from the whole
// pose and the local subgraph alone did not (measured: README). It costs one 298 -> 64 -> G MLP per frame.
//
// File (HDF5, written by gp train-gcn): version, garment name, topology hash, the garment it predicts on
// (garment_vertices, garment_faces, body rest frame [m]), the subgraph table (table_node, table_weight), the
// normalization (garment_mean, garment_scale, joint_mean, joint_scale, output_scale; shape_mean, shape_scale with
// shape_input), and each dense layer as
// <stack>_<k>_weight (out x in) and <stack>_<k>_bias; attributes: config and training notes.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/body/arm_clearance.h"
#include "garment_prediction/core/learn/gcn/gcn_features.h"
#include "garment_prediction/core/learn/gcn/packed_dense.h"
#include "garment_prediction/core/learn/gcn/subgraph_sampler.h"

namespace gp {

constexpr int kGcnModelVersion = 1;

struct GcnModelConfig {
  int encoder_hidden = 32;  ///< hidden width of the node encoders
  int latent = 16;          ///< C: channels aggregated over each subgraph (the cost that scales with p)
  int decoder_hidden = 48;  ///< hidden width of the two decoder layers
  int pose_code = 16;       ///< G: width of the per-frame pose code given to every vertex (0: none)
  /// true: the output is the change of r from t to t+1 (the state integrates it); false: r(t+1) itself. The
  /// shipped models predict r(t+1) without their state: fed back, the state drifted on this physics (README).
  bool delta_output = false;
  /// false: the network never sees its state r(t), r(t-1) (their normalization scale is 0): a per-frame model of
  /// pose and body motion (skinned velocities included), stable by construction (with delta_output false).
  bool state_input = false;
  /// true: the body's betas (kGcnShapeFeatures) join the 24 joints' features in the pose code's input (needs
  /// pose_code > 0). Files without the attribute predate it: off.
  bool shape_input = true;
  /// E: a learned code per garment vertex, given to the decoder beside its inputs (0: none). The node-adaptive
  /// embeddings of spatio-temporal GCNs (AGCRN, Graph WaveNet): what a vertex's rest position and subgraph do not
  /// say of how it hangs. Files without the attribute predate it: 0.
  int vertex_embedding = 8;
  /// Lags k [frames] of the recent-motion features (historyFeatures, gcn_features.h) in the pose code's input
  /// (needs pose_code > 0), increasing; empty: none. Files without the attribute predate it: none.
  std::vector<int> history_lags;
  float leaky_slope = 0.1f; ///< Leaky ReLU after every layer but a stack's last
  SamplerConfig sampler;    ///< p, alpha, beta
};

struct DenseLayer {
  MatrixXfR W;          ///< out x in
  Eigen::VectorXf b;    ///< out
};

struct GcnModel {
  GcnModelConfig config;
  std::vector<DenseLayer> garment_encoder;  ///< kGcnGarmentFeatures -> hidden -> latent
  std::vector<DenseLayer> joint_encoder;    ///< kGcnJointFeatures -> hidden -> latent
  std::vector<DenseLayer> pose_encoder;     ///< 24 kGcnJointFeatures (+ kGcnShapeFeatures) -> 64 -> pose_code
                                            ///< (empty if pose_code is 0)
  std::vector<DenseLayer> decoder;          ///< kGcnGarmentFeatures + 2 latent + pose_code + E -> hidden -> hidden -> 3
  MatrixXfR vertex_embedding;               ///< N x E (config.vertex_embedding)
  Eigen::VectorXf garment_mean, garment_scale;  ///< input normalization: (x - mean) * scale
  Eigen::VectorXf joint_mean, joint_scale;
  Eigen::VectorXf shape_mean, shape_scale;  ///< kGcnShapeFeatures each; a scale of 0 drops a beta never varied
  Eigen::VectorXf history_mean, history_scale;  ///< gcnHistoryInputs each (empty without history_lags)
  Eigen::Vector3f output_scale = Eigen::Vector3f::Ones();  ///< output [m] = decoder output * output_scale
  SubgraphTable table;
  TriangleMesh garment_rest;  ///< the mesh the model predicts on, body rest pose [m]
  std::string garment_name;
  int source_vertices = 0;            ///< the garment the division was made from (the node's garment file)
  uint64_t source_topology_hash = 0;  ///< topologyHash of that garment
  double fps = 30.0;          ///< frame rate it was trained at [Hz]
  /// The opening its truth gave the poses it was trained on (the dataset's scene): given to every pose it is fed
  /// (GcnPredictor, unless they are the truth's already), so it predicts for the body the cloth met. A file
  /// without it (made before it): none.
  LimbClearance limbs;
  std::map<std::string, std::string> notes;  ///< training provenance (seed, dataset, error), stored as attributes
};

/// Recent-motion inputs of the pose code: kGcnHistoryPerLag per lag.
inline int gcnHistoryInputs(const GcnModelConfig& c) { return kGcnHistoryPerLag * static_cast<int>(c.history_lags.size()); }

/// Width of the pose encoder's input: the 24 joints' features, plus the betas with shape_input, plus the
/// recent-motion features with history_lags.
inline int gcnPoseInputs(const GcnModelConfig& c) {
  return kNumJoints * kGcnJointFeatures + (c.shape_input ? kGcnShapeFeatures : 0) + gcnHistoryInputs(c);
}

/// Fresh weights (uniform +-1/sqrt(in), seeded), identity normalization, for `garment_rest` and `table`.
GcnModel initGcnModel(const GcnModelConfig& config, const TriangleMesh& garment_rest, SubgraphTable table,
                      unsigned seed);

/// FNV-1a over the vertex count and the faces: what a model must share with the garment it is run on.
uint64_t topologyHash(const TriangleMesh& mesh);

/// The next state from the current one and the pass's output (delta_output: r + out; else out), into r_next.
inline void advanceState(const GcnModel& model, const MatrixX3fR& r_cur, const MatrixX3fR& out, MatrixX3fR& r_next) {
  if (model.config.delta_output) {
    r_next = r_cur + out;
  } else {
    r_next = out;
  }
}

/// Throws InputError naming both files unless `garment` (as loaded from `garment_what`) is the garment the model
/// was made for: same vertex count and topology hash.
void checkModelFitsGarment(const GcnModel& model, const TriangleMesh& garment, const std::string& model_what,
                           const std::string& garment_what);

/// Throws InputError naming the part whose shape does not match the config (layers, normalization, table).
void validateGcnModel(const GcnModel& model);

/// Writes atomically; throws FileError.
void saveGcnModel(const GcnModel& model, const std::string& path);
/// Reads and validates; throws FileError naming the file and what is wrong (version, shapes, table, hash).
GcnModel loadGcnModel(const std::string& path);

}  // namespace gp
