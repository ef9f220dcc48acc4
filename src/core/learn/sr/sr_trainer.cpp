#include "garment_prediction/core/learn/sr/sr_trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "../checkpoint.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/sr/geometry_image.h"
#include "sr_network.h"

namespace gp {

void ImageErrors::add(const std::vector<float>& a, const std::vector<float>& b) {
  const size_t m = a.size() / 3;
  if (a.size() != b.size() || a.size() % 3 != 0) throw InputError("image errors: the images differ in size");
  double sum = mean_mm * pixels;
  for (size_t p = 0; p < m; ++p) {
    const double dx = a[p] - b[p], dy = a[m + p] - b[m + p], dz = a[2 * m + p] - b[2 * m + p];
    const double e = 1000.0 * std::sqrt(dx * dx + dy * dy + dz * dz);
    sum += e;
    max_mm = std::max(max_mm, e);
  }
  pixels += static_cast<long>(m);
  mean_mm = pixels > 0 ? sum / pixels : 0.0;
}

std::vector<int> predictedFrames(const SrModelConfig& c, int T, int stride) {
  const int N = c.frames / 2;
  const int first = c.causal ? 2 * N : N, last = c.causal ? T - 1 : T - 1 - N;
  std::vector<int> out;
  for (int t = first; t <= last; t += std::max(1, stride)) out.push_back(t);
  return out;
}

std::vector<const std::vector<float>*> windowFor(const SrModelConfig& c, const std::vector<std::vector<float>>& coarse,
                                                 int t) {
  const int first = c.causal ? t - (c.frames - 1) : t - c.frames / 2;
  if (first < 0 || first + c.frames > static_cast<int>(coarse.size())) throw InputError("sr window: frame out of range");
  std::vector<const std::vector<float>*> w;
  for (int k = 0; k < c.frames; ++k) w.push_back(&coarse[first + k]);
  return w;
}

namespace {

std::vector<std::vector<float>> imagesOf(const ClothSequence& seq, int grid, const std::string& what) {
  if (seq.rest.V.rows() != grid * grid) {
    throw FileError(what + ": " + std::to_string(seq.rest.V.rows()) + " vertices, the plan says " + std::to_string(grid) +
                    " x " + std::to_string(grid));
  }
  const GeometryImageSampler s = makeImageSampler(gridUv(grid, grid), seq.rest.F, grid);
  std::vector<std::vector<float>> out(seq.frames.size());
  for (size_t t = 0; t < seq.frames.size(); ++t) sampleImage(s, seq.frames[t], out[t]);
  return out;
}

}  // namespace

SrData loadSrData(const std::string& dir) {
  SrData d;
  d.dir = dir;
  std::vector<SrSequenceSpec> plan;
  loadSrPlan(dir + "/plan.yaml", d.config, plan);
  if (d.config.fine_grid % d.config.coarse_grid != 0) {
    throw FileError(dir + "/plan.yaml: fine_grid must be a multiple of coarse_grid (the sub-pixel factor)");
  }
  for (const SrSequenceSpec& s : plan) {
    SrSequenceImages im;
    im.name = s.name;
    im.validation = s.validation;
    const std::string base = dir + "/" + s.name;
    const ClothSequence coarse = loadSequence(base + "_coarse.h5"), fine = loadSequence(base + "_fine.h5");
    if (coarse.frames.size() != fine.frames.size()) throw FileError(base + ": the coarse and fine runs differ in length");
    if (d.scene.empty()) {
      d.scene = coarse.scene;
      d.coarse_faces = coarse.rest.F;
      d.fine_faces = fine.rest.F;
    }
    im.coarse = imagesOf(coarse, d.config.coarse_grid, base + "_coarse.h5");
    im.fine = imagesOf(fine, d.config.fine_grid, base + "_fine.h5");
    if (s.validation && std::filesystem::exists(base + "_fine_free.h5")) {
      im.fine_free = imagesOf(loadSequence(base + "_fine_free.h5"), d.config.fine_grid, base + "_fine_free.h5");
    }
    d.sequences.push_back(std::move(im));
  }
  return d;
}

namespace {

torch::Tensor charbonnier(const torch::Tensor& pred, const torch::Tensor& target, double unit_m) {
  const torch::Tensor d = (pred - target) / unit_m;
  return torch::sqrt(d.pow(2).sum(1) + 1e-6).mean();  // eps = 1e-3, squared
}

ImageErrors validate(const SrModel& model, const SrData& data, int stride, int threads) {
  ImageErrors e;
  std::vector<float> out;
  for (const SrSequenceImages& s : data.sequences) {
    if (!s.validation) continue;
    for (int t : predictedFrames(model.config(), static_cast<int>(s.coarse.size()), stride)) {
      model.predict(windowFor(model.config(), s.coarse, t), out, threads);
      e.add(out, s.fine[t]);
    }
  }
  return e;
}

}  // namespace

SrModel trainSr(const SrData& data, const SrTrainConfig& config, const std::function<void(const SrEpochReport&)>& on_epoch,
                const std::function<void(long, long)>& on_progress) {
  const SrModelConfig& mc = config.model;
  const int n = data.config.coarse_grid, N = data.config.fine_grid;
  if (N != n * mc.scale) {
    throw InputError("train-sr: the dataset's grids (" + std::to_string(n) + " -> " + std::to_string(N) +
                     ") do not match the model's scale " + std::to_string(mc.scale));
  }
  torch::set_num_threads(std::max(1, config.threads));
  SrModel model(mc, n, config.seed);
  model.notes["seed"] = std::to_string(config.seed);
  model.notes["dataset"] = data.dir;
  model.notes["scene"] = data.scene;
  model.notes["coarse_grid"] = std::to_string(n);
  model.notes["fine_grid"] = std::to_string(N);
  model.notes["coarse_substeps"] = std::to_string(data.config.coarse_substeps);
  auto& net = model.impl().net;
  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(config.learning_rate));

  // Training windows: (sequence, reference frame).
  std::vector<std::pair<int, int>> windows;
  for (size_t s = 0; s < data.sequences.size(); ++s) {
    if (data.sequences[s].validation) continue;
    for (int t : predictedFrames(mc, static_cast<int>(data.sequences[s].coarse.size()))) windows.emplace_back(s, t);
  }
  if (windows.empty()) throw InputError("train-sr: no training windows in " + data.dir);

  const Checkpoint ckpt{config.checkpoint_dir};
  int start_epoch = 0;
  double earlier_s = 0.0;
  if (config.resume) {
    ckpt.requireResumable();
    SrModel saved = SrModel::load(ckpt.model());
    {
      torch::NoGradGuard no_grad;
      auto dst = net->named_parameters();
      for (const auto& item : saved.impl().net->named_parameters()) {
        if (!dst.contains(item.key()) || dst[item.key()].sizes() != item.value().sizes()) {
          throw FileError(ckpt.model() + ": the checkpoint is of another network configuration");
        }
        dst[item.key()].copy_(item.value());
      }
    }
    ckpt.restore(optimizer, start_epoch, earlier_s);
  }

  const long total = static_cast<long>(config.epochs) * config.iterations_per_epoch;
  const auto t0 = std::chrono::steady_clock::now();
  const int F = mc.frames, m = 3 * n * n, M = 3 * N * N;
  torch::Tensor x = torch::empty({config.batch, F, 3, n, n}), y = torch::empty({config.batch, 3, N, N});
  for (int epoch = start_epoch; epoch < config.epochs; ++epoch) {
    net->train();
    std::mt19937 rng(config.seed * 7919u + epoch);  // per epoch: a resumed run draws what the uninterrupted one would
    std::uniform_int_distribution<size_t> pick(0, windows.size() - 1);
    double loss_sum = 0.0, lr = config.learning_rate;
    for (int it = 0; it < config.iterations_per_epoch; ++it) {
      const long done = static_cast<long>(epoch) * config.iterations_per_epoch + it;
      lr = config.learning_rate;
      for (double milestone : {0.5, 0.75, 0.9}) {
        if (done >= milestone * total) lr *= 0.5;
      }
      for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      float* px = x.data_ptr<float>();
      float* py = y.data_ptr<float>();
      for (int b = 0; b < config.batch; ++b) {
        const auto [s, t] = windows[pick(rng)];
        const auto w = windowFor(mc, data.sequences[s].coarse, t);
        for (int f = 0; f < F; ++f) std::copy(w[f]->begin(), w[f]->end(), px + (b * F + f) * m);
        std::copy(data.sequences[s].fine[t].begin(), data.sequences[s].fine[t].end(), py + b * M);
      }
      optimizer.zero_grad();
      const torch::Tensor loss = charbonnier(net->forward(x), y, mc.residual_scale_m);
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      if (on_progress) on_progress(done + 1, total);
    }
    net->eval();
    const ImageErrors v = validate(model, data, config.validation_stride, config.threads);
    torch::set_num_threads(std::max(1, config.threads));
    SrEpochReport r;
    r.epoch = epoch + 1;
    r.train_loss = loss_sum / config.iterations_per_epoch;
    r.validation_error_mm = v.mean_mm;
    r.validation_max_mm = v.max_mm;
    r.learning_rate = lr;
    r.seconds = earlier_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    model.notes["validation_error_mm"] = std::to_string(v.mean_mm);
    model.notes["train_seconds"] = std::to_string(static_cast<long>(r.seconds));
    if (!config.checkpoint_dir.empty()) {
      ckpt.write([&](const std::string& epoch_dir) { model.save(epoch_dir + "/" + ckpt.model_file); }, optimizer,
                 epoch + 1, r.seconds);
    }
    if (on_epoch) on_epoch(r);
  }
  net->eval();
  return model;
}

}  // namespace gp
