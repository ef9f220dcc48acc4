#include "garment_prediction/core/learn/gcn/gcn_model.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <omp.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/fnv_hash.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"

namespace gp {

namespace {

DenseLayer randomLayer(int in, int out, float gain, std::mt19937& rng) {
  DenseLayer l;
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float bound = gain / std::sqrt(static_cast<float>(in));
  l.W = MatrixXfR::NullaryExpr(out, in, [&] { return bound * u(rng); });
  l.b = Eigen::VectorXf::Zero(out);
  return l;
}

std::vector<int> stackWidths(const GcnModelConfig& c, const std::string& stack) {
  if (stack == "garment_encoder") return {kGcnGarmentFeatures, c.encoder_hidden, c.latent};
  if (stack == "joint_encoder") return {kGcnJointFeatures, c.encoder_hidden, c.latent};
  if (stack == "pose_encoder") return c.pose_code > 0 ? std::vector<int>{gcnPoseInputs(c), 64, c.pose_code} : std::vector<int>{0};
  return {kGcnGarmentFeatures + 2 * c.latent + c.pose_code + c.vertex_embedding, c.decoder_hidden, c.decoder_hidden, 3};
}

const char* const kStacks[] = {"garment_encoder", "joint_encoder", "pose_encoder", "decoder"};

std::vector<DenseLayer>& stackOf(GcnModel& m, const std::string& name) {
  if (name == "garment_encoder") return m.garment_encoder;
  if (name == "joint_encoder") return m.joint_encoder;
  if (name == "pose_encoder") return m.pose_encoder;
  return m.decoder;
}

const std::vector<DenseLayer>& stackOf(const GcnModel& m, const std::string& name) {
  return stackOf(const_cast<GcnModel&>(m), name);
}

int readInt(const H5Reader& in, const std::string& name) {
  try {
    return std::stoi(in.attribute(name));
  } catch (const std::exception&) {
    throw FileError(in.path() + ": attribute '" + name + "' is missing or not an integer");
  }
}

double readNumber(const H5Reader& in, const std::string& name) {
  try {
    return std::stod(in.attribute(name));
  } catch (const std::exception&) {
    throw FileError(in.path() + ": attribute '" + name + "' is missing or not a number");
  }
}

Eigen::VectorXf readVector(const H5Reader& in, const std::string& name, size_t n) {
  const H5Array a = in.read(name, {n});
  Eigen::VectorXf v(n);
  for (size_t i = 0; i < n; ++i) v[i] = static_cast<float>(a.values[i]);
  return v;
}

}  // namespace

GcnModel initGcnModel(const GcnModelConfig& config, const TriangleMesh& garment_rest, SubgraphTable table,
                      unsigned seed) {
  GcnModel m;
  m.config = config;
  std::mt19937 rng(seed);
  for (const char* stack : kStacks) {
    const std::vector<int> w = stackWidths(config, stack);
    for (size_t k = 0; k + 1 < w.size(); ++k) {
      // The decoder's last layer starts small: the untrained model predicts almost no change.
      const float gain = std::string(stack) == "decoder" && k + 2 == w.size() ? 0.1f : 1.0f;
      stackOf(m, stack).push_back(randomLayer(w[k], w[k + 1], gain, rng));
    }
  }
  // After the layers, so a model without embeddings draws the weights it always did.
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  m.vertex_embedding = MatrixXfR::NullaryExpr(garment_rest.V.rows(), config.vertex_embedding, [&] { return u(rng); });
  m.garment_mean = Eigen::VectorXf::Zero(kGcnGarmentFeatures);
  m.garment_scale = Eigen::VectorXf::Ones(kGcnGarmentFeatures);
  m.joint_mean = Eigen::VectorXf::Zero(kGcnJointFeatures);
  m.joint_scale = Eigen::VectorXf::Ones(kGcnJointFeatures);
  m.shape_mean = Eigen::VectorXf::Zero(kGcnShapeFeatures);
  m.shape_scale = Eigen::VectorXf::Ones(kGcnShapeFeatures);
  m.history_mean = Eigen::VectorXf::Zero(gcnHistoryInputs(config));
  m.history_scale = Eigen::VectorXf::Ones(gcnHistoryInputs(config));
  m.table = std::move(table);
  m.garment_rest = garment_rest;
  validateGcnModel(m);
  return m;
}

uint64_t topologyHash(const TriangleMesh& mesh) {
  Fnv1a h;
  h.u64(static_cast<uint64_t>(mesh.V.rows()));
  for (int f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) h.u64(static_cast<uint64_t>(mesh.F(f, k)));
  }
  return h.value();
}

void checkModelFitsGarment(const GcnModel& model, const TriangleMesh& garment, const std::string& model_what,
                           const std::string& garment_what) {
  const uint64_t hash = topologyHash(garment);
  if (model.source_vertices != garment.V.rows() || model.source_topology_hash != hash) {
    throw InputError(model_what + " was made for a garment of " + std::to_string(model.source_vertices) +
                     " vertices (topology hash " + std::to_string(model.source_topology_hash) + "), but " + garment_what +
                     " has " + std::to_string(garment.V.rows()) + " vertices (topology hash " + std::to_string(hash) + ")");
  }
}

void validateGcnModel(const GcnModel& m) {
  const GcnModelConfig& c = m.config;
  if (c.encoder_hidden < 1 || c.latent < 1 || c.decoder_hidden < 1 || c.pose_code < 0 || c.vertex_embedding < 0) {
    throw InputError("model widths must be positive");
  }
  if (!c.state_input && c.delta_output) {
    throw InputError("a model without its state must predict r(t+1), not its change (state_input off, delta_output on)");
  }
  if (c.shape_input && c.pose_code == 0) throw InputError("shape_input needs a pose code (pose_code > 0)");
  if (!(m.limbs.arm_m >= 0 && m.limbs.leg_m >= 0) || !std::isfinite(m.limbs.arm_m + m.limbs.leg_m)) {
    throw InputError("the limbs' clearances must be finite and non-negative");
  }
  if (!c.history_lags.empty() && c.pose_code == 0) throw InputError("history_lags need a pose code (pose_code > 0)");
  if (c.history_lags.size() > kGcnMaxHistoryLags) throw InputError("more than " + std::to_string(kGcnMaxHistoryLags) + " history lags");
  for (size_t l = 0; l < c.history_lags.size(); ++l) {
    if (c.history_lags[l] < 1 || c.history_lags[l] > kGcnMaxHistoryLag || (l > 0 && c.history_lags[l] <= c.history_lags[l - 1])) {
      throw InputError("history_lags must increase within 1.." + std::to_string(kGcnMaxHistoryLag) + " frames");
    }
  }
  if (m.history_mean.size() != gcnHistoryInputs(c) || m.history_scale.size() != gcnHistoryInputs(c)) {
    throw InputError("history normalization has " + std::to_string(m.history_mean.size()) + " values for " +
                     std::to_string(gcnHistoryInputs(c)) + " recent-motion inputs");
  }
  for (const char* stack : kStacks) {
    const std::vector<int> w = stackWidths(c, stack);
    const auto& layers = stackOf(m, stack);
    if (layers.size() + 1 != w.size()) {
      throw InputError(std::string(stack) + ": " + std::to_string(layers.size()) + " layers, expected " +
                       std::to_string(w.size() - 1));
    }
    for (size_t k = 0; k < layers.size(); ++k) {
      if (layers[k].W.rows() != w[k + 1] || layers[k].W.cols() != w[k] || layers[k].b.size() != w[k + 1]) {
        throw InputError(std::string(stack) + " layer " + std::to_string(k) + ": " + std::to_string(layers[k].W.rows()) +
                         " x " + std::to_string(layers[k].W.cols()) + ", expected " + std::to_string(w[k + 1]) + " x " +
                         std::to_string(w[k]));
      }
      if (!layers[k].W.allFinite() || !layers[k].b.allFinite()) {
        throw InputError(std::string(stack) + " layer " + std::to_string(k) + " has non-finite weights");
      }
    }
  }
  if (m.garment_mean.size() != kGcnGarmentFeatures || m.garment_scale.size() != kGcnGarmentFeatures ||
      m.joint_mean.size() != kGcnJointFeatures || m.joint_scale.size() != kGcnJointFeatures ||
      m.shape_mean.size() != kGcnShapeFeatures || m.shape_scale.size() != kGcnShapeFeatures) {
    throw InputError("normalization vectors do not match the feature counts");
  }
  validateMesh(m.garment_rest, "model garment");
  const int n = static_cast<int>(m.garment_rest.V.rows());
  if (m.vertex_embedding.rows() != n || m.vertex_embedding.cols() != c.vertex_embedding) {
    throw InputError("vertex embedding is " + std::to_string(m.vertex_embedding.rows()) + " x " +
                     std::to_string(m.vertex_embedding.cols()) + ", expected " + std::to_string(n) + " x " +
                     std::to_string(c.vertex_embedding));
  }
  if (!m.vertex_embedding.allFinite()) throw InputError("vertex embedding has non-finite values");
  if (m.table.rows != n) {
    throw InputError("subgraph table has " + std::to_string(m.table.rows) + " rows for " + std::to_string(n) +
                     " garment vertices");
  }
  validateSubgraphTable(m.table, n + kNumJoints, "subgraph table");
}

void saveGcnModel(const GcnModel& m, const std::string& path) {
  validateGcnModel(m);
  H5Writer out(path);
  out.setAttribute("format", "garment_prediction gcn");
  out.setAttribute("version", std::to_string(kGcnModelVersion));
  out.setAttribute("garment_name", m.garment_name);
  out.setAttribute("topology_hash", std::to_string(topologyHash(m.garment_rest)));
  out.setAttribute("fps", m.fps);
  out.setAttribute("arm_clearance_m", m.limbs.arm_m);
  out.setAttribute("leg_clearance_m", m.limbs.leg_m);
  out.setAttribute("source_vertices", std::to_string(m.source_vertices));
  out.setAttribute("source_topology_hash", std::to_string(m.source_topology_hash));
  const GcnModelConfig& c = m.config;
  out.setAttribute("encoder_hidden", std::to_string(c.encoder_hidden));
  out.setAttribute("latent", std::to_string(c.latent));
  out.setAttribute("decoder_hidden", std::to_string(c.decoder_hidden));
  out.setAttribute("pose_code", std::to_string(c.pose_code));
  out.setAttribute("delta_output", c.delta_output ? "1" : "0");
  out.setAttribute("state_input", c.state_input ? "1" : "0");
  out.setAttribute("shape_input", c.shape_input ? "1" : "0");
  out.setAttribute("vertex_embedding", std::to_string(c.vertex_embedding));
  if (!c.history_lags.empty()) {
    std::string lags;
    for (int k : c.history_lags) lags += (lags.empty() ? "" : ",") + std::to_string(k);
    out.setAttribute("history_lags", lags);
  }
  std::ostringstream slope;
  slope.precision(9);
  slope << c.leaky_slope;
  out.setAttribute("leaky_slope", slope.str());
  out.setAttribute("sampler_p", std::to_string(c.sampler.size_p));
  out.setAttribute("sampler_alpha", std::to_string(c.sampler.alpha));
  out.setAttribute("sampler_beta", std::to_string(c.sampler.beta));
  out.setAttribute("sampler_max_hops", std::to_string(c.sampler.max_hops));
  for (const auto& [k, v] : m.notes) out.setAttribute("note_" + k, v);
  const size_t n = m.garment_rest.V.rows();
  out.writeDoubles("garment_vertices", m.garment_rest.V.data(), {n, 3});
  out.writeInts("garment_faces", m.garment_rest.F.data(), {static_cast<size_t>(m.garment_rest.F.rows()), 3});
  const std::vector<size_t> table_dims = {static_cast<size_t>(m.table.rows), static_cast<size_t>(m.table.width)};
  out.writeInts("table_node", m.table.node.data(), table_dims);
  out.writeFloats("table_weight", m.table.weight.data(), table_dims);
  out.writeFloats("garment_mean", m.garment_mean.data(), {kGcnGarmentFeatures});
  out.writeFloats("garment_scale", m.garment_scale.data(), {kGcnGarmentFeatures});
  out.writeFloats("joint_mean", m.joint_mean.data(), {kGcnJointFeatures});
  out.writeFloats("joint_scale", m.joint_scale.data(), {kGcnJointFeatures});
  out.writeFloats("output_scale", m.output_scale.data(), {3});
  if (c.vertex_embedding > 0) {
    out.writeFloats("vertex_embedding", m.vertex_embedding.data(), {n, static_cast<size_t>(c.vertex_embedding)});
  }
  if (!c.history_lags.empty()) {
    out.writeFloats("history_mean", m.history_mean.data(), {static_cast<size_t>(m.history_mean.size())});
    out.writeFloats("history_scale", m.history_scale.data(), {static_cast<size_t>(m.history_scale.size())});
  }
  if (c.shape_input) {
    out.writeFloats("shape_mean", m.shape_mean.data(), {kGcnShapeFeatures});
    out.writeFloats("shape_scale", m.shape_scale.data(), {kGcnShapeFeatures});
  }
  for (const char* stack : kStacks) {
    const auto& layers = stackOf(m, stack);
    for (size_t k = 0; k < layers.size(); ++k) {
      const std::string base = std::string(stack) + "_" + std::to_string(k);
      out.writeFloats(base + "_weight", layers[k].W.data(),
                      {static_cast<size_t>(layers[k].W.rows()), static_cast<size_t>(layers[k].W.cols())});
      out.writeFloats(base + "_bias", layers[k].b.data(), {static_cast<size_t>(layers[k].b.size())});
    }
  }
  out.commit();
}

GcnModel loadGcnModel(const std::string& path) {
  const H5Reader in(path);
  if (in.attribute("format") != "garment_prediction gcn") throw FileError(path + ": not a garment_prediction GCN model");
  const int version = readInt(in, "version");
  if (version != kGcnModelVersion) {
    throw FileError(path + ": model version " + std::to_string(version) + ", this build reads version " +
                    std::to_string(kGcnModelVersion));
  }
  GcnModel m;
  m.garment_name = in.attribute("garment_name");
  m.fps = readNumber(in, "fps");
  if (!in.attribute("arm_clearance_m").empty()) m.limbs.arm_m = readNumber(in, "arm_clearance_m");
  if (!in.attribute("leg_clearance_m").empty()) m.limbs.leg_m = readNumber(in, "leg_clearance_m");
  m.source_vertices = readInt(in, "source_vertices");
  try {
    m.source_topology_hash = std::stoull(in.attribute("source_topology_hash"));
  } catch (const std::exception&) {
    throw FileError(path + ": attribute 'source_topology_hash' is missing or not a number");
  }
  GcnModelConfig& c = m.config;
  c.encoder_hidden = readInt(in, "encoder_hidden");
  c.latent = readInt(in, "latent");
  c.decoder_hidden = readInt(in, "decoder_hidden");
  c.pose_code = readInt(in, "pose_code");
  c.delta_output = readInt(in, "delta_output") != 0;
  c.state_input = readInt(in, "state_input") != 0;
  c.shape_input = !in.attribute("shape_input").empty() && readInt(in, "shape_input") != 0;
  c.vertex_embedding = in.attribute("vertex_embedding").empty() ? 0 : readInt(in, "vertex_embedding");
  const std::string lags = in.attribute("history_lags");
  if (!lags.empty()) {
    std::stringstream ss(lags);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        size_t used = 0;
        c.history_lags.push_back(std::stoi(item, &used));
        if (used != item.size()) throw std::invalid_argument(item);
      } catch (const std::exception&) {
        throw FileError(path + ": attribute 'history_lags' is not a list of frame counts: '" + lags + "'");
      }
    }
    if (c.history_lags.size() > kGcnMaxHistoryLags) throw FileError(path + ": more than " + std::to_string(kGcnMaxHistoryLags) + " history lags");
  }
  c.leaky_slope = static_cast<float>(readNumber(in, "leaky_slope"));
  c.sampler.size_p = readInt(in, "sampler_p");
  c.sampler.alpha = readNumber(in, "sampler_alpha");
  c.sampler.beta = readNumber(in, "sampler_beta");
  c.sampler.max_hops = readInt(in, "sampler_max_hops");
  const int max_width = 4096;
  if (c.encoder_hidden < 1 || c.latent < 1 || c.decoder_hidden < 1 || c.encoder_hidden > max_width ||
      c.latent > max_width || c.decoder_hidden > max_width || c.pose_code < 0 || c.pose_code > max_width ||
      c.vertex_embedding < 0 || c.vertex_embedding > max_width || c.sampler.size_p < 1 || c.sampler.size_p > 100000) {
    throw FileError(path + ": widths or subgraph size out of range");
  }
  const H5Array V = in.read("garment_vertices", {0, 3});
  const H5Array F = in.read("garment_faces", {0, 3});
  m.garment_rest.V = Eigen::Map<const MatrixX3dR>(V.values.data(), V.dims[0], 3);
  m.garment_rest.F = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(F.values.data(), F.dims[0], 3)
                         .cast<int>();
  const size_t n = V.dims[0], p = c.sampler.size_p;
  const H5Array node = in.read("table_node", {n, p});
  const H5Array weight = in.read("table_weight", {n, p});
  m.table.rows = static_cast<int>(n);
  m.table.width = static_cast<int>(p);
  m.table.config = c.sampler;
  m.table.node.assign(node.values.begin(), node.values.end());
  m.table.weight.assign(weight.values.begin(), weight.values.end());
  m.garment_mean = readVector(in, "garment_mean", kGcnGarmentFeatures);
  m.garment_scale = readVector(in, "garment_scale", kGcnGarmentFeatures);
  m.joint_mean = readVector(in, "joint_mean", kGcnJointFeatures);
  m.joint_scale = readVector(in, "joint_scale", kGcnJointFeatures);
  m.output_scale = readVector(in, "output_scale", 3);
  if (c.vertex_embedding > 0) {
    const H5Array E = in.read("vertex_embedding", {n, static_cast<size_t>(c.vertex_embedding)});
    m.vertex_embedding = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
                             E.values.data(), n, c.vertex_embedding).cast<float>();
  } else {
    m.vertex_embedding.resize(n, 0);
  }
  m.shape_mean = c.shape_input ? readVector(in, "shape_mean", kGcnShapeFeatures) : Eigen::VectorXf::Zero(kGcnShapeFeatures);
  m.shape_scale = c.shape_input ? readVector(in, "shape_scale", kGcnShapeFeatures) : Eigen::VectorXf::Ones(kGcnShapeFeatures);
  const size_t h = static_cast<size_t>(gcnHistoryInputs(c));
  m.history_mean = h ? readVector(in, "history_mean", h) : Eigen::VectorXf();
  m.history_scale = h ? readVector(in, "history_scale", h) : Eigen::VectorXf();
  for (const char* stack : kStacks) {
    const std::vector<int> w = stackWidths(c, stack);
    for (size_t k = 0; k + 1 < w.size(); ++k) {
      const std::string base = std::string(stack) + "_" + std::to_string(k);
      const H5Array W = in.read(base + "_weight", {static_cast<size_t>(w[k + 1]), static_cast<size_t>(w[k])});
      DenseLayer l;
      l.W = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(W.values.data(), w[k + 1], w[k])
                .cast<float>();
      l.b = readVector(in, base + "_bias", w[k + 1]);
      stackOf(m, stack).push_back(std::move(l));
    }
  }
  try {
    validateGcnModel(m);
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  const std::string hash = in.attribute("topology_hash");
  if (hash != std::to_string(topologyHash(m.garment_rest))) {
    throw FileError(path + ": topology hash " + hash + " does not match its own garment (" +
                    std::to_string(topologyHash(m.garment_rest)) + "): the file is corrupt");
  }
  for (const char* key : {"seed", "dataset", "train_seconds", "validation_error_mm", "command"}) {
    const std::string v = in.attribute(std::string("note_") + key);
    if (!v.empty()) m.notes[key] = v;
  }
  return m;
}

}  // namespace gp
