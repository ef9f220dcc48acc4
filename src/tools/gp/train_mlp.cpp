// gp train-mlp: the TailorNet-style MLP baseline on a garment dataset's original mesh, with checkpoints for --resume.

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "garment_prediction/bench/mlp_baseline.h"

namespace gp::cli {
namespace {

struct TrainMlpOptions {
  std::string dataset, out, body = dataDir() + "/models/mannequin.h5";
  MlpBaselineConfig config;
};

void runTrainMlp(TrainMlpOptions o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.config.checkpoint_dir.empty()) o.config.checkpoint_dir = o.out + ".ckpt";
  GcnDatasetOptions dopt;
  dopt.multiprecision = false;
  dopt.body_model_path = o.body;
  const GcnDataset data = loadGcnDataset(o.dataset, dopt);
  warnUnmarkedSequences(data);
  std::printf("%s: %d vertices (original mesh), %zu sequences\n", o.dataset.c_str(),
              static_cast<int>(data.garment.V.rows()), data.sequences.size());
  const MlpBaseline mlp = MlpBaseline::train(data, o.config, [&](int epoch, double loss, double val_mm) {
    std::printf("epoch %3d  loss %.5f  validation error %.2f mm (per frame, no rollout)  %.0f s\n", epoch, loss, val_mm,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::fflush(stdout);
  });
  mlp.save(o.out);
  std::printf("wrote %s (%ld parameters, %.1f MB of float32)\n", o.out.c_str(), mlp.numParameters(),
              4.0 * mlp.numParameters() / 1e6);
}

}  // namespace

Command addTrainMlp(CLI::App& app) {
  auto o = std::make_shared<TrainMlpOptions>();
  auto* cmd = app.add_subcommand("train-mlp", "Train the TailorNet-style MLP baseline (pose, shape -> offsets)");
  cmd->add_option("--dataset", o->dataset, "dataset directory (gp dataset)")->required();
  cmd->add_option("--out", o->out, "model file (LibTorch archive)")->required();
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  cmd->add_option("--hidden", o->config.hidden, "hidden width")->capture_default_str();
  cmd->add_option("--epochs", o->config.epochs, "epochs")->capture_default_str();
  cmd->add_option("--batch", o->config.batch, "frames per minibatch")->capture_default_str();
  cmd->add_option("--lr", o->config.learning_rate, "Adam learning rate")->capture_default_str();
  cmd->add_option("--seed", o->config.seed, "seed")->capture_default_str();
  cmd->add_option("--threads", o->config.threads, "LibTorch threads")->capture_default_str();
  cmd->add_option("--checkpoint-dir", o->config.checkpoint_dir, "checkpoints (default: <out>.ckpt)");
  cmd->add_flag("--resume", o->config.resume, "continue from the checkpoint");
  return {cmd, [o] { runTrainMlp(*o); }};
}

}  // namespace gp::cli
