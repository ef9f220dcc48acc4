#pragma once
// The subgraph GCN's weights, its file, and its fused forward pass (paper eq. 12): per node an encoder (garment
// vertices and joints have their own), the aggregation g over each vertex's sampled subgraph (a weighted sum over
// the fixed-width table of subgraph_sampler.h), and the update c, a decoder of [own input, own code, aggregate]
// that outputs the change of the residual r (gcn_features.h) from t to t+1.
//
// File (HDF5, written by gp train-gcn): version, garment name, topology hash, the garment it predicts on
// (garment_vertices, garment_faces, body rest frame [m]), the subgraph table (table_node, table_weight), the
// normalization (garment_mean, garment_scale, joint_mean, joint_scale, output_scale), and each dense layer as
// <stack>_<k>_weight (out x in) and <stack>_<k>_bias; attributes: config and training notes.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/learn/gcn_features.h"
#include "garment_prediction/core/learn/subgraph_sampler.h"

namespace gp {

constexpr int kGcnModelVersion = 1;

struct GcnModelConfig {
  int encoder_hidden = 32;  ///< hidden width of the node encoders
  int latent = 16;          ///< C: channels aggregated over each subgraph (the cost that scales with p)
  int decoder_hidden = 48;  ///< hidden width of the two decoder layers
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
  std::vector<DenseLayer> decoder;          ///< kGcnGarmentFeatures + 2 latent -> hidden -> hidden -> 3
  Eigen::VectorXf garment_mean, garment_scale;  ///< input normalization: (x - mean) * scale
  Eigen::VectorXf joint_mean, joint_scale;
  Eigen::Vector3f output_scale = Eigen::Vector3f::Ones();  ///< delta r = decoder output * output_scale [m]
  SubgraphTable table;
  TriangleMesh garment_rest;  ///< the mesh the model predicts on, body rest pose [m]
  std::string garment_name;
  int source_vertices = 0;            ///< the garment the division was made from (the node's garment file)
  uint64_t source_topology_hash = 0;  ///< topologyHash of that garment
  double fps = 30.0;          ///< frame rate it was trained at [Hz]
  std::map<std::string, std::string> notes;  ///< training provenance (seed, dataset, error), stored as attributes
};

/// Fresh weights (uniform +-1/sqrt(in), seeded), identity normalization, for `garment_rest` and `table`.
GcnModel initGcnModel(const GcnModelConfig& config, const TriangleMesh& garment_rest, SubgraphTable table,
                      unsigned seed);

/// FNV-1a over the vertex count and the faces: what a model must share with the garment it is run on.
uint64_t topologyHash(const TriangleMesh& mesh);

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

/// Scratch for the fused pass, sized once for a model (no allocation per call).
struct GcnWorkspace {
  explicit GcnWorkspace(const GcnModel& model);
  MatrixXfR hidden;      ///< (N + 24) x max hidden width
  MatrixXfR code;        ///< (N + 24) x latent: encoder outputs, garment rows then joints
  MatrixXfR aggregate;   ///< N x latent
  MatrixXfR dec_hidden0, dec_hidden1;  ///< N x decoder hidden
  // Layers with the input normalization folded in.
  DenseLayer garment_in, joint_in, decoder_in_x;
};

/// The fused forward pass: X_garment (N x kGcnGarmentFeatures, raw, row-major), X_joint (24 x kGcnJointFeatures)
/// -> delta_r (N x 3) [m], on `threads` threads (OpenMP, rows split in blocks). Allocates nothing.
void gcnForward(const GcnModel& model, const float* X_garment, const float* X_joint, GcnWorkspace& ws,
                float* delta_r, int threads);

}  // namespace gp
