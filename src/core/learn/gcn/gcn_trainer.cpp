#include "garment_prediction/core/learn/gcn/gcn_trainer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>

#include <torch/torch.h>

#include "../checkpoint.h"
#include "gcn_torch_net.h"
#include "penetration_term.h"
#include "state_noise.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"

namespace gp {

namespace {

torch::Tensor normalized(const MatrixXfR& X, const Eigen::VectorXf& mean, const Eigen::VectorXf& scale) {
  const MatrixXfR Z = (X.rowwise() - mean.transpose()) * scale.asDiagonal();
  return torch::from_blob(const_cast<float*>(Z.data()), {Z.rows(), Z.cols()}).clone();
}

struct Sample {
  int seq, frame;  ///< predicts frame + 1 from frame and frame - 1
};

/// Everything one step reads, for F frames, with the (noisy) state given.
struct StepInputs {
  std::vector<std::array<BodyFrame, 3>> frames;  ///< F: the body frames of t - 1, t and t + 1 (makeFrames)
  std::vector<BodyFrame> past;                    ///< the history's lags' frames (scratch)
  MatrixX3fR residual;                            ///< scratch
  MatrixXfR Xg, Xj, Xs, Xh;  ///< F N x 18, F 24 x 12, F x 10, F x H (raw)
  MatrixXfR target;     ///< F N x 3: r(t+1) - r_in(t) (or r(t+1)), normalized by the output scale
};

/// The body frames of sample f (its frames t - 1, t and t + 1) into in.frames[f].
void makeFrames(const GcnDataset& data, const Sample& sample, int f, StepInputs& in) {
  if (static_cast<int>(in.frames.size()) <= f) in.frames.resize(f + 1);
  const GcnSequence& s = data.sequences[sample.seq];
  for (int k = 0; k < 3; ++k) s.bodyFrame(sample.frame - 1 + k, in.frames[f][k]);
}

/// Sample f's physics residual at its frame t + dt (dt -1, 0 or 1), from its frames (makeFrames).
const MatrixX3fR& residualOf(const GcnDataset& data, const Sample& sample, int f, int dt, StepInputs& in) {
  data.sequences[sample.seq].residual(sample.frame + dt, in.frames[f][1 + dt], in.residual);
  return in.residual;
}

/// The step's inputs for `samples`, their body frames made (makeFrames).
void buildStep(const GcnDataset& data, const GcnModel& model, const std::vector<Sample>& samples,
               const std::vector<const MatrixX3fR*>& r_cur, const std::vector<const MatrixX3fR*>& r_prev,
               StepInputs& in) {
  const int n = static_cast<int>(model.garment_rest.V.rows()), F = static_cast<int>(samples.size());
  in.Xg.resize(static_cast<Eigen::Index>(F) * n, kGcnGarmentFeatures);
  in.Xj.resize(static_cast<Eigen::Index>(F) * kNumJoints, kGcnJointFeatures);
  in.Xs.resize(F, kGcnShapeFeatures);
  in.Xh.resize(F, gcnHistoryInputs(model.config));
  in.target.resize(static_cast<Eigen::Index>(F) * n, 3);
  for (int f = 0; f < F; ++f) {
    const GcnSequence& s = data.sequences[samples[f].seq];
    const int t = samples[f].frame;
    const auto& [prev, cur, next] = in.frames[f];
    garmentFeatures(prev, cur, next, *r_cur[f], *r_prev[f], data.rest_relative, data.fps,
                    in.Xg.data() + static_cast<size_t>(f) * n * kGcnGarmentFeatures, 0, n);
    jointFeatures(prev, cur, next, data.fps, in.Xj.data() + static_cast<size_t>(f) * kNumJoints * kGcnJointFeatures);
    in.Xs.row(f) = next.betas.transpose();
    if (in.Xh.cols()) historyFeatures(s, t + 1, next, model.config.history_lags, in.past, in.Xh.row(f).data());
    const MatrixX3fR& r_next = residualOf(data, samples[f], f, 1, in);
    const MatrixX3fR target = model.config.delta_output ? MatrixX3fR(r_next - *r_cur[f]) : r_next;
    in.target.middleRows(static_cast<Eigen::Index>(f) * n, n) = target * model.output_scale.cwiseInverse().asDiagonal();
  }
}

/// The normalized recent-motion features of a step (undefined without history_lags).
torch::Tensor historyInput(const GcnModel& model, const StepInputs& in) {
  if (model.config.history_lags.empty()) return torch::Tensor();
  return normalized(in.Xh, model.history_mean, model.history_scale);
}

double learningRate(double base, int epoch_in_stage, int stage_epochs) {
  double lr = base;
  if (epoch_in_stage >= stage_epochs / 2) lr *= 0.5;
  if (epoch_in_stage >= (3 * stage_epochs) / 4) lr *= 0.5;
  return lr;
}

/// Mean validation error [mm] from each sequence's first motion frame on the original garment, as gp eval measures
/// it: of rollouts from the run-time start at frame 0 (or of single steps from the physics state).
double validationErrorMm(const GcnModel& model, const GcnDataset& data, int threads, bool teacher_forcing) {
  double sum = 0.0;
  int count = 0;
  std::vector<MatrixX3fR> X;
  for (const GcnSequence& s : data.sequences) {
    if (!s.spec.validation) continue;
    const int first = s.firstScoredFrame();
    // A rollout from the start at frame 0 predicts frame `first`; teacher forcing is given it and predicts from
    // the frame after.
    rolloutGcn(model, data, s, teacher_forcing ? first : 0, X, threads, teacher_forcing);
    X.erase(X.begin(), X.begin() + (teacher_forcing ? 1 : first));
    sum += originalGarmentErrorM(data, s, X, teacher_forcing ? first + 1 : first);
    ++count;
  }
  return count ? 1000.0 * sum / count : 0.0;
}

/// What a training step reads besides the network: the data, the model's normalisation and tables, the pool of
/// training frames, the per-vertex loss weights, the state noise and the penetration term (null: none).
struct TrainStep {
  const GcnDataset& data;
  const GcnModel& model;
  const GcnTrainConfig& config;
  const std::vector<Sample>& pool;
  const torch::Tensor &full_node, &full_weight, &all_vertices, &share;
  std::mt19937& rng;
  StateNoise& noise;
  StepInputs& in;
  PenetrationTerm* penetration;
};

/// Per-row loss of normalized predictions against targets (rows x 3), weighed by `weight` (rows) and averaged.
torch::Tensor vertexLoss(const torch::Tensor& pred, const torch::Tensor& target, const torch::Tensor& weight,
                         const GcnModel& model, const GcnTrainConfig& config) {
  if (config.loss == GcnLoss::kSquared) return ((pred - target).square().sum(1) * weight).mean();
  const Eigen::Vector3f& s = model.output_scale;
  const torch::Tensor scale = torch::tensor({s.x(), s.y(), s.z()});
  const double eps2 = config.charbonnier_eps_m * config.charbonnier_eps_m;
  const torch::Tensor e2 = ((pred - target) * scale).square().sum(1);
  return (((e2 + eps2).sqrt() - config.charbonnier_eps_m) * weight).mean();
}

/// Stage 1's loss: F frames, a random set of vertex subgraphs in each.
torch::Tensor oneStepLoss(GcnNet& net, const TrainStep& step) {
  const auto& [data, model, config, pool, full_node, full_weight, all_vertices, share, rng, noise, in, penetration] =
      step;
  const int n = static_cast<int>(data.garment.V.rows()), p = model.table.width;
  const int F = config.frames_per_batch, B = std::min(config.vertices_per_frame, n);
  std::vector<Sample> samples(F);
  std::vector<MatrixX3fR> noisy_cur(F), noisy_prev(F);
  std::vector<const MatrixX3fR*> rc(F), rp(F);
  for (int f = 0; f < F; ++f) {
    samples[f] = pool[std::uniform_int_distribution<size_t>(0, pool.size() - 1)(rng)];
    makeFrames(data, samples[f], f, in);
    noisy_cur[f] = residualOf(data, samples[f], f, 0, in);
    noisy_prev[f] = residualOf(data, samples[f], f, -1, in);
    noise.add(rng, noisy_cur[f], noisy_prev[f]);
    rc[f] = &noisy_cur[f];
    rp[f] = &noisy_prev[f];
  }
  buildStep(data, model, samples, rc, rp, in);
  std::vector<int32_t> nodes(static_cast<size_t>(F) * B * p), self(static_cast<size_t>(F) * B),
      self_code(static_cast<size_t>(F) * B), self_vertex(static_cast<size_t>(F) * B);
  std::vector<float> weights(nodes.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (int f = 0; f < F; ++f) {
    std::shuffle(order.begin(), order.end(), rng);
    for (int b = 0; b < B; ++b) {
      const int v = order[b], row = f * B + b;
      self[row] = f * n + v;
      self_code[row] = f * (n + kNumJoints) + v;
      self_vertex[row] = v;
      for (int k = 0; k < p; ++k) {
        nodes[static_cast<size_t>(row) * p + k] = f * (n + kNumJoints) + model.table.node[static_cast<size_t>(v) * p + k];
        weights[static_cast<size_t>(row) * p + k] = model.table.weight[static_cast<size_t>(v) * p + k];
      }
    }
  }
  const torch::Tensor xg = normalized(in.Xg, model.garment_mean, model.garment_scale);
  const torch::Tensor xj = normalized(in.Xj, model.joint_mean, model.joint_scale);
  const torch::Tensor code = net->encode(xg, xj, F);
  // Cloned: backward runs after these vectors are gone.
  const torch::Tensor node_t = torch::from_blob(nodes.data(), {F * B, p}, torch::kInt32).clone();
  const torch::Tensor weight_t = torch::from_blob(weights.data(), {F * B, p}).clone();
  const torch::Tensor agg = subgraphAggregate(code, node_t, weight_t);
  const torch::Tensor self_t = torch::from_blob(self.data(), {F * B}, torch::kInt32).to(torch::kLong);
  const torch::Tensor self_code_t = torch::from_blob(self_code.data(), {F * B}, torch::kInt32).to(torch::kLong);
  const torch::Tensor pose = net->poseCode(xj, normalized(in.Xs, model.shape_mean, model.shape_scale),
                                           historyInput(model, in), F);
  const torch::Tensor frame_of_row = torch::arange(F, torch::kLong).repeat_interleave(B);
  const torch::Tensor self_vertex_t = torch::from_blob(self_vertex.data(), {F * B}, torch::kInt32).to(torch::kLong);
  const torch::Tensor pred = net->decode(xg.index_select(0, self_t), code.index_select(0, self_code_t), agg,
                                         pose.defined() ? pose.index_select(0, frame_of_row) : pose, self_vertex_t);
  const torch::Tensor target =
      torch::from_blob(in.target.data(), {static_cast<int64_t>(F) * n, 3}).index_select(0, self_t);
  const torch::Tensor row_share = share.index_select(0, self_vertex_t);
  const torch::Tensor loss = vertexLoss(pred, target, row_share, model, config);
  if (!penetration) return loss;
  std::vector<std::pair<int, int>> predicted(F);
  for (int f = 0; f < F; ++f) predicted[f] = {samples[f].seq, samples[f].frame + 1};
  return loss + config.penetration_weight * (*penetration)(pred, predicted, self_vertex, B, rc, row_share);
}

/// Stage 2's loss: one sequence window of K steps unrolled on whole frames, each step fed the model's detached
/// output (global_it: the iteration's number in the stage, which sets K).
torch::Tensor rolloutLoss(GcnNet& net, const TrainStep& step, int global_it) {
  const auto& [data, model, config, pool, full_node, full_weight, all_vertices, share, rng, noise, in, penetration] =
      step;
  (void)penetration;  // stage 2 fits rollouts to the physics alone
  const int n = static_cast<int>(data.garment.V.rows());
  const int K = std::min(config.rollout_max_steps, 1 + global_it / std::max(1, config.rollout_ramp));
  Sample start;
  do {
    start = pool[std::uniform_int_distribution<size_t>(0, pool.size() - 1)(rng)];
  } while (start.frame + K >= data.sequences[start.seq].heldOutFrom(config.held_out_share));
  makeFrames(data, start, 0, in);
  MatrixX3fR r_cur = residualOf(data, start, 0, 0, in);
  MatrixX3fR r_prev = residualOf(data, start, 0, -1, in);
  noise.add(rng, r_cur, r_prev);
  std::vector<torch::Tensor> losses;
  for (int k = 0; k < K; ++k) {
    const Sample here{start.seq, start.frame + k};
    if (k > 0) makeFrames(data, here, 0, in);  // the start's were made for its state
    buildStep(data, model, {here}, {&r_cur}, {&r_prev}, in);
    const torch::Tensor xg = normalized(in.Xg, model.garment_mean, model.garment_scale);
    const torch::Tensor xj = normalized(in.Xj, model.joint_mean, model.joint_scale);
    const torch::Tensor code = net->encode(xg, xj, 1);
    const torch::Tensor agg = subgraphAggregate(code, full_node, full_weight);
    const torch::Tensor pose = net->poseCode(xj, normalized(in.Xs, model.shape_mean, model.shape_scale),
                                             historyInput(model, in), 1);
    const torch::Tensor pred = net->decode(xg, code.slice(0, 0, n), agg,
                                           pose.defined() ? pose.expand({n, pose.size(1)}) : pose, all_vertices);
    const torch::Tensor target = torch::from_blob(in.target.data(), {n, 3}).clone();
    losses.push_back(vertexLoss(pred, target, share, model, config));
    const torch::Tensor predicted = pred.detach().contiguous();
    const MatrixX3fR dr =
        Eigen::Map<const MatrixX3fR>(predicted.data_ptr<float>(), n, 3) * model.output_scale.asDiagonal();
    r_prev = r_cur;
    advanceState(model, r_prev, dr, r_cur);
  }
  return torch::stack(losses).mean();
}

}  // namespace

void fitNormalization(const GcnDataset& data, GcnModel& model, double held_out_share) {
  const int n = static_cast<int>(model.garment_rest.V.rows());
  Eigen::VectorXd gs = Eigen::VectorXd::Zero(kGcnGarmentFeatures), gss = gs;
  Eigen::VectorXd js = Eigen::VectorXd::Zero(kGcnJointFeatures), jss = js;
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(kGcnShapeFeatures), sss = ss;
  const int H = gcnHistoryInputs(model.config);
  Eigen::VectorXd hs = Eigen::VectorXd::Zero(H), hss = hs;
  Eigen::Vector3d os = Eigen::Vector3d::Zero();
  long gn = 0, jn = 0, sn = 0;
  MatrixXfR Xg(n, kGcnGarmentFeatures), Xj(kNumJoints, kGcnJointFeatures);
  Eigen::VectorXf Xh(H);
  std::array<BodyFrame, 3> frames;  // t - 1, t, t + 1
  std::vector<BodyFrame> past;
  std::array<MatrixX3fR, 3> r;      // their residuals
  for (const GcnSequence& s : data.sequences) {
    if (s.spec.validation) continue;
    for (int t = s.firstScoredFrame(); t + 1 < s.heldOutFrom(held_out_share); t += 5) {
      for (int k = 0; k < 3; ++k) {
        s.bodyFrame(t - 1 + k, frames[k]);
        s.residual(t - 1 + k, frames[k], r[k]);
      }
      garmentFeatures(frames[0], frames[1], frames[2], r[1], r[0], data.rest_relative, data.fps, Xg.data(), 0, n);
      jointFeatures(frames[0], frames[1], frames[2], data.fps, Xj.data());
      const Eigen::MatrixXd G = Xg.cast<double>(), J = Xj.cast<double>();
      gs += G.colwise().sum().transpose();
      gss += G.array().square().matrix().colwise().sum().transpose();
      js += J.colwise().sum().transpose();
      jss += J.array().square().matrix().colwise().sum().transpose();
      const Eigen::VectorXd B = frames[2].betas.cast<double>();
      ss += B;
      sss += B.cwiseProduct(B);
      if (H) {
        historyFeatures(s, t + 1, frames[2], model.config.history_lags, past, Xh.data());
        const Eigen::VectorXd h = Xh.cast<double>();
        hs += h;
        hss += h.cwiseProduct(h);
      }
      ++sn;
      const MatrixX3fR out = model.config.delta_output ? MatrixX3fR(r[2] - r[1]) : r[2];
      os += out.cast<double>().array().square().matrix().colwise().sum().transpose();
      gn += n;
      jn += kNumJoints;
    }
  }
  if (gn == 0) throw InputError("no training frames to normalize with");
  // `constant`: the scale of a feature that never varied (1 keeps gravity of a joint that never turns from blowing
  // up; 0 drops it).
  auto scale = [](const Eigen::VectorXd& sum, const Eigen::VectorXd& sq, long count, double constant) {
    const Eigen::VectorXd mean = sum / count;
    const Eigen::VectorXd var = (sq / count - mean.cwiseProduct(mean)).cwiseMax(0.0);
    return Eigen::VectorXd(var.unaryExpr([&](double v) { return v > 1e-12 ? 1.0 / std::sqrt(v) : constant; }));
  };
  model.garment_mean = (gs / gn).cast<float>();
  model.garment_scale = scale(gs, gss, gn, 1.0).cast<float>();
  model.joint_mean = (js / jn).cast<float>();
  model.joint_scale = scale(js, jss, jn, 1.0).cast<float>();
  model.shape_mean = (ss / sn).cast<float>();
  // A beta the training bodies never varied would reach untrained weights on another body: dropped.
  model.shape_scale = scale(ss, sss, sn, 0.0).cast<float>();
  model.history_mean = (hs / sn).cast<float>();
  model.history_scale = scale(hs, hss, sn, 1.0).cast<float>();
  model.output_scale = (os / gn).cwiseSqrt().cwiseMax(1e-5).cast<float>();
  if (!model.config.state_input) {
    // Channels 0-5 are r(t) and r(t) - r(t-1): a zero scale removes them from every layer.
    model.garment_mean.head(6).setZero();
    model.garment_scale.head(6).setZero();
  }
}

MatrixX3fR gcnForwardTorch(const GcnModel& model, const MatrixXfR& X_garment, const MatrixXfR& X_joint,
                           const MatrixXfR& X_shape, const MatrixXfR& X_history) {
  torch::NoGradGuard no_grad;
  GcnNet net(model.config, model.garment_rest.V.rows());
  loadWeights(net, model);
  const int n = static_cast<int>(model.garment_rest.V.rows()), p = model.table.width;
  const torch::Tensor xg = normalized(X_garment, model.garment_mean, model.garment_scale);
  const torch::Tensor xj = normalized(X_joint, model.joint_mean, model.joint_scale);
  const torch::Tensor node = torch::from_blob(const_cast<int32_t*>(model.table.node.data()), {n, p}, torch::kInt32);
  const torch::Tensor weight = torch::from_blob(const_cast<float*>(model.table.weight.data()), {n, p});
  const torch::Tensor code = net->encode(xg, xj, 1);
  const torch::Tensor agg = subgraphAggregate(code, node, weight);
  const torch::Tensor xs = normalized(X_shape, model.shape_mean, model.shape_scale);
  const torch::Tensor xh = model.config.history_lags.empty()
                               ? torch::Tensor()
                               : normalized(X_history, model.history_mean, model.history_scale);
  const torch::Tensor pose = net->poseCode(xj, xs, xh, 1);
  const torch::Tensor out =
      net->decode(xg, code.slice(0, 0, n), agg, pose.defined() ? pose.expand({n, pose.size(1)}) : pose,
                  torch::arange(n, torch::kLong)).contiguous();
  MatrixX3fR dr = Eigen::Map<const MatrixX3fR>(out.data_ptr<float>(), n, 3);
  return dr * model.output_scale.asDiagonal();
}

GcnModel trainGcn(const GcnDataset& data, const GcnTrainConfig& config,
                  const std::function<void(const GcnEpochReport&)>& on_epoch,
                  const std::function<void(long, long)>& on_progress) {
  torch::set_num_threads(std::max(1, config.threads));
  torch::manual_seed(config.seed);
  const int n = static_cast<int>(data.garment.V.rows());
  const GarmentGraph graph = [&] {
    SmplBody body(data.body_model);
    return buildGarmentGraph(data.garment, body.restJoints(), data.body_model->parents);
  }();
  GcnModel model = initGcnModel(config.model, data.garment, sampleSubgraphs(graph, config.model.sampler), config.seed);
  model.garment_name = data.garment_name;
  model.fps = data.fps;
  model.limbs = data.limbs;
  const TriangleMesh& source = data.source_garment.V.rows() > 0 ? data.source_garment : data.garment;
  model.source_vertices = static_cast<int>(source.V.rows());
  model.source_topology_hash = topologyHash(source);
  fitNormalization(data, model, config.held_out_share);

  GcnNet net(config.model, n);
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(config.learning_rate));
  int start_epoch = 0;
  double earlier_seconds = 0.0;
  const Checkpoint ckpt{config.checkpoint_dir};
  if (config.resume) {
    ckpt.requireResumable();
    GcnModel saved = loadGcnModel(ckpt.model());
    if (topologyHash(saved.garment_rest) != topologyHash(model.garment_rest) || saved.table.node != model.table.node) {
      throw FileError(ckpt.model() + ": the checkpoint is of another garment or subgraph table");
    }
    model = saved;
    ckpt.restore(optimizer, start_epoch, earlier_seconds);
  }
  loadWeights(net, model);
  // The running average lives in a second network; the checkpoint keeps it beside the last iterate.
  const bool averaging = config.weight_average > 0.0;
  GcnNet average(config.model, n);
  if (averaging) {
    const std::string average_path = config.resume ? ckpt.file(start_epoch, "average.h5") : "";
    loadWeights(average, config.resume && std::filesystem::exists(average_path) ? loadGcnModel(average_path) : model);
  }
  const std::vector<torch::Tensor> params = net->parameters(), average_params = average->parameters();

  std::vector<Sample> pool;
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    if (data.sequences[s].spec.validation) continue;
    const GcnSequence& seq = data.sequences[s];
    const int end = seq.heldOutFrom(config.held_out_share);
    for (int t = seq.firstScoredFrame(); t + 1 < end; ++t) pool.push_back({static_cast<int>(s), t});
  }
  if (pool.empty()) throw InputError("the dataset has no training frames");
  const int p = model.table.width;
  const torch::Tensor full_node = torch::from_blob(model.table.node.data(), {n, p}, torch::kInt32).clone();
  const torch::Tensor full_weight = torch::from_blob(model.table.weight.data(), {n, p}).clone();
  const torch::Tensor all_vertices = torch::arange(n, torch::kLong);
  const torch::Tensor share = [&] {
    if (!config.original_share_loss || data.original_share.size() != n) return torch::ones({n});
    return torch::from_blob(const_cast<float*>(data.original_share.data()), {n}).clone();
  }();

  const int total_epochs = config.epochs + config.rollout_epochs;
  const long total_iterations = static_cast<long>(config.epochs) * config.iterations_per_epoch +
                                static_cast<long>(config.rollout_epochs) * config.rollout_iterations_per_epoch;
  long iterations_done = static_cast<long>(std::min(start_epoch, config.epochs)) * config.iterations_per_epoch +
                         static_cast<long>(std::max(0, start_epoch - config.epochs)) * config.rollout_iterations_per_epoch;
  const auto t0 = std::chrono::steady_clock::now();
  StepInputs in;
  std::unique_ptr<PenetrationTerm> penetration;
  if (config.penetration_weight > 0.0) {
    penetration = std::make_unique<PenetrationTerm>(data, model, config.penetration_clearance_m);
  }
  for (int epoch = start_epoch; epoch < total_epochs; ++epoch) {
    const bool rollout = epoch >= config.epochs;
    // Seeded per epoch, so a resumed run draws what the uninterrupted one would have.
    std::mt19937 rng(config.seed * 7919u + static_cast<unsigned>(epoch));
    StateNoise noise(data.garment.V, {config.state_noise_m, config.state_noise_smooth_m, config.state_noise_radius_m,
                                      config.state_noise_blobs});
    const TrainStep step{data,  model, config, pool, full_node, full_weight, all_vertices, share,
                         rng,   noise, in,     penetration.get()};
    const double lr = rollout ? learningRate(config.rollout_learning_rate, epoch - config.epochs, config.rollout_epochs)
                              : learningRate(config.learning_rate, epoch, config.epochs);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    const int iterations = rollout ? config.rollout_iterations_per_epoch : config.iterations_per_epoch;
    double loss_sum = 0.0;
    for (int it = 0; it < iterations; ++it) {
      optimizer.zero_grad();
      torch::Tensor loss;
      if (!rollout) {
        loss = oneStepLoss(net, step);
      } else {
        loss = rolloutLoss(net, step, (epoch - config.epochs) * config.rollout_iterations_per_epoch + it);
      }
      loss.backward();
      torch::nn::utils::clip_grad_norm_(net->parameters(), config.grad_clip);
      optimizer.step();
      if (averaging) {
        torch::NoGradGuard no_grad;
        const double k = static_cast<double>(iterations_done);
        const double decay = std::min(config.weight_average, (1.0 + k) / (10.0 + k));
        for (size_t i = 0; i < params.size(); ++i) average_params[i].mul_(decay).add_(params[i].detach(), 1.0 - decay);
      }
      loss_sum += loss.item<double>();
      ++iterations_done;
      if (on_progress) on_progress(iterations_done, total_iterations);
    }
    storeWeights(net, model);
    GcnModel averaged;
    if (averaging) {
      averaged = model;
      storeWeights(average, averaged);
    }
    const GcnModel& reported = averaging ? averaged : model;
    GcnEpochReport r;
    r.epoch = epoch + 1;
    r.stage = rollout ? "rollout" : "one_step";
    r.train_loss = loss_sum / iterations;
    r.validation_error_mm = validationErrorMm(reported, data, config.threads, false);
    r.validation_one_step_mm = validationErrorMm(reported, data, config.threads, true);
    r.learning_rate = lr;
    r.seconds = earlier_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    model.notes["validation_error_mm"] = std::to_string(r.validation_error_mm);
    model.notes["train_seconds"] = std::to_string(r.seconds);
    model.notes["seed"] = std::to_string(config.seed);
    if (!config.checkpoint_dir.empty()) {
      if (averaging) averaged.notes = model.notes;
      const auto save = [&](const std::string& epoch_dir) {
        saveGcnModel(model, epoch_dir + "/" + ckpt.model_file);
        if (averaging) saveGcnModel(averaged, epoch_dir + "/average.h5");
      };
      ckpt.write(save, optimizer, epoch + 1, r.seconds);
    }
    if (on_epoch) on_epoch(r);
  }
  if (averaging) storeWeights(average, model);
  return model;
}

}  // namespace gp
