#include "garment_prediction/bench/mlp_baseline.h"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <random>

#include <torch/torch.h>

#include "../core/learn/checkpoint.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"

namespace gp {

namespace {

struct MlpNetImpl : torch::nn::Module {
  MlpNetImpl(int hidden, int vertices) {
    l0 = register_module("l0", torch::nn::Linear(kMlpInputs, hidden));
    l1 = register_module("l1", torch::nn::Linear(hidden, hidden));
    l2 = register_module("l2", torch::nn::Linear(hidden, 3 * vertices));
    register_buffer("output_scale", torch::ones({3 * vertices}));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    return l2(torch::relu(l1(torch::relu(l0(x))))) * named_buffers()["output_scale"];
  }
  torch::nn::Linear l0{nullptr}, l1{nullptr}, l2{nullptr};
};
TORCH_MODULE(MlpNet);

torch::Tensor inputOf(const SmplPose& pose) {
  const Eigen::Matrix<double, kPoseFeatureDim, 1> f = poseFeature(pose);
  torch::Tensor x = torch::empty({kMlpInputs});
  float* p = x.data_ptr<float>();
  for (int i = 0; i < kPoseFeatureDim; ++i) p[i] = static_cast<float>(f[i]);
  for (int i = 0; i < kNumBetas; ++i) p[kPoseFeatureDim + i] = static_cast<float>(pose.betas[i]);
  return x;
}

}  // namespace

struct MlpBaseline::Impl {
  Impl(int hidden, int vertices) : net(hidden, vertices), hidden(hidden), vertices(vertices) {}
  MlpNet net;
  int hidden, vertices;
  int64_t topology = 0;  ///< the garment's topologyHash (gcn_model.h) when trained here; 0: not known
};

MlpBaseline::MlpBaseline(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MlpBaseline::MlpBaseline(MlpBaseline&&) noexcept = default;
MlpBaseline& MlpBaseline::operator=(MlpBaseline&&) noexcept = default;
MlpBaseline::~MlpBaseline() = default;

int MlpBaseline::numVertices() const { return impl_->vertices; }

long MlpBaseline::numParameters() const {
  long n = 0;
  for (const auto& p : impl_->net->parameters()) n += p.numel();
  return n;
}

MlpBaseline MlpBaseline::train(const GcnDataset& data, const MlpBaselineConfig& config,
                               const std::function<void(int, double, double)>& on_epoch) {
  torch::set_num_threads(std::max(1, config.threads));
  torch::manual_seed(config.seed);
  const int n = static_cast<int>(data.garment.V.rows());
  auto impl = std::make_unique<Impl>(config.hidden, n);
  impl->topology = static_cast<int64_t>(topologyHash(data.garment));
  std::vector<std::pair<int, int>> train, val;
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    const GcnSequence& seq = data.sequences[s];
    for (int t = seq.first_motion_frame; t < seq.frames(); ++t) (seq.spec.validation ? val : train).emplace_back(s, t);
  }
  if (train.empty()) throw InputError("the dataset has no training frames");
  auto batchOf = [&](const std::vector<std::pair<int, int>>& items, size_t begin, size_t end, torch::Tensor& x,
                     torch::Tensor& y) {
    const int64_t b = static_cast<int64_t>(end - begin);
    x = torch::empty({b, kMlpInputs});
    y = torch::empty({b, 3 * n});
    BodyFrame frame;
    MatrixX3fR r;
    for (size_t k = begin; k < end; ++k) {
      const GcnSequence& s = data.sequences[items[k].first];
      x[k - begin] = inputOf(s.poses[items[k].second]);
      s.bodyFrame(items[k].second, frame);
      s.residual(items[k].second, frame, r);
      std::copy_n(r.data(), 3 * n, y.data_ptr<float>() + (k - begin) * 3 * n);
    }
  };
  {
    // Output scale: the residual's spread per coordinate over the training frames.
    torch::Tensor x, y;
    batchOf(train, 0, std::min<size_t>(train.size(), 512), x, y);
    torch::NoGradGuard no_grad;
    impl->net->named_buffers()["output_scale"].copy_(y.std(0).clamp_min(1e-4));
  }
  const Checkpoint ckpt{config.checkpoint_dir, "model.pt"};
  if (config.resume) {
    ckpt.requireResumable();
    read(*impl, ckpt.model());
  }
  torch::optim::Adam opt(impl->net->parameters(), torch::optim::AdamOptions(config.learning_rate));
  std::mt19937 rng(config.seed);
  int first_epoch = 0;
  double earlier_seconds = 0.0;
  if (config.resume) {
    ckpt.restore(opt, first_epoch, earlier_seconds);
    for (int epoch = 0; epoch < first_epoch; ++epoch) std::shuffle(train.begin(), train.end(), rng);  // its draws
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (int epoch = first_epoch; epoch < config.epochs; ++epoch) {
    double lr = config.learning_rate;
    if (epoch >= config.epochs / 2) lr *= 0.5;
    if (epoch >= 3 * config.epochs / 4) lr *= 0.5;
    for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    std::shuffle(train.begin(), train.end(), rng);
    double loss_sum = 0.0;
    int batches = 0;
    const torch::Tensor scale = impl->net->named_buffers()["output_scale"];
    for (size_t b = 0; b < train.size(); b += config.batch) {
      torch::Tensor x, y;
      batchOf(train, b, std::min(train.size(), b + config.batch), x, y);
      opt.zero_grad();
      // Eq. 14 on offsets, normalized per coordinate like the GCN's loss.
      const torch::Tensor loss = ((impl->net->forward(x) - y) / scale).square().view({x.size(0), n, 3}).sum(2).mean();
      loss.backward();
      opt.step();
      loss_sum += loss.item<double>();
      ++batches;
    }
    double val_mm = 0.0;
    if (!val.empty()) {
      torch::NoGradGuard no_grad;
      double sum = 0.0;
      for (size_t b = 0; b < val.size(); b += 256) {
        torch::Tensor x, y;
        batchOf(val, b, std::min(val.size(), b + 256), x, y);
        // |R (r_pred - r_true)| = |r_pred - r_true|: the vertex error without rebuilding positions.
        sum += (impl->net->forward(x) - y).view({x.size(0), n, 3}).norm(2, 2).sum().item<double>();
      }
      val_mm = 1000.0 * sum / (static_cast<double>(val.size()) * n);
    }
    if (!ckpt.dir.empty()) {
      const double seconds =
          earlier_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ckpt.write([&](const std::string& epoch_dir) { write(*impl, epoch_dir + "/" + ckpt.model_file); }, opt,
                 epoch + 1, seconds);
    }
    if (on_epoch) on_epoch(epoch + 1, loss_sum / batches, val_mm);
  }
  return MlpBaseline(std::move(impl));
}

void MlpBaseline::save(const std::string& path) const { write(*impl_, path); }

void MlpBaseline::write(const Impl& impl, const std::string& path) {
  try {
    torch::serialize::OutputArchive archive;
    impl.net->save(archive);
    archive.write("hidden", torch::tensor(static_cast<int64_t>(impl.hidden)));
    archive.write("vertices", torch::tensor(static_cast<int64_t>(impl.vertices)));
    archive.write("topology", torch::tensor(impl.topology));
    archive.save_to(path + ".tmp");
  } catch (const c10::Error& e) {
    throw FileError(path + ": cannot write (" + e.what_without_backtrace() + ")");
  }
  if (std::rename((path + ".tmp").c_str(), path.c_str()) != 0) throw FileError(path + ": cannot rename into place");
}

namespace {
/// The archive at path and its sizes, checked against the file's bytes before anything is allocated for them.
void openArchive(const std::string& path, torch::serialize::InputArchive& archive, int64_t& hidden, int64_t& vertices) {
  const size_t bytes = checkedFileSize(path, 1024 * kMiB, "MLP baseline");
  archive.load_from(path);
  torch::Tensor h, v;
  archive.read("hidden", h);
  archive.read("vertices", v);
  hidden = h.item<int64_t>();
  vertices = v.item<int64_t>();
  // The output layer's weights must be in the file.
  if (hidden < 1 || hidden > 8192 || vertices < 1 || vertices > static_cast<int64_t>(kMaxMeshElements) ||
      static_cast<size_t>(hidden) * 3 * static_cast<size_t>(vertices) * sizeof(float) > bytes) {
    throw FileError(path + ": an MLP of " + std::to_string(hidden) + " hidden units for " + std::to_string(vertices) +
                    " vertices does not fit the file's " + std::to_string(bytes) + " bytes");
  }
}
}  // namespace

void MlpBaseline::read(Impl& impl, const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    int64_t hidden = 0, vertices = 0;
    openArchive(path, archive, hidden, vertices);
    if (hidden != impl.hidden || vertices != impl.vertices) {
      throw FileError(path + ": an MLP of " + std::to_string(hidden) + " hidden units for " + std::to_string(vertices) +
                      " vertices, not " + std::to_string(impl.hidden) + " for " + std::to_string(impl.vertices));
    }
    torch::Tensor topology;
    if (!archive.try_read("topology", topology) || topology.item<int64_t>() != impl.topology) {
      throw FileError(path + ": the checkpoint is of another garment");
    }
    impl.net->load(archive);
  } catch (const c10::Error& e) {
    throw FileError(path + ": not an MLP baseline (" + e.what_without_backtrace() + ")");
  }
}

MlpBaseline MlpBaseline::load(const std::string& path) {
  try {
    torch::serialize::InputArchive archive;
    int64_t hidden = 0, vertices = 0;
    openArchive(path, archive, hidden, vertices);
    auto impl = std::make_unique<Impl>(static_cast<int>(hidden), static_cast<int>(vertices));
    torch::Tensor topology;
    if (archive.try_read("topology", topology)) impl->topology = topology.item<int64_t>();
    impl->net->load(archive);
    return MlpBaseline(std::move(impl));
  } catch (const c10::Error& e) {
    throw FileError(path + ": not an MLP baseline (" + e.what_without_backtrace() + ")");
  }
}

void MlpBaseline::predict(const SmplPose& pose, MatrixX3fR& r_out) const {
  c10::InferenceMode guard;
  const torch::Tensor y = impl_->net->forward(inputOf(pose).unsqueeze(0)).contiguous();
  if (r_out.rows() != impl_->vertices) r_out.resize(impl_->vertices, 3);
  std::copy_n(y.data_ptr<float>(), 3 * impl_->vertices, r_out.data());
}

}  // namespace gp
