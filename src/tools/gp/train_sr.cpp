// gp train-sr: trains the geometry-image super-resolution network on an SR dataset (gp dataset --scene) and writes
// the model, its loss curve (CSV and PNG) and checkpoints for --resume.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/sr/sr_trainer.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct TrainSrOptions {
  std::string dataset, out, loss_csv;
  SrTrainConfig config;
};

void runTrainSr(TrainSrOptions o) {
  if (o.config.checkpoint_dir.empty()) o.config.checkpoint_dir = stem(o.out) + ".ckpt";
  if (o.loss_csv.empty()) o.loss_csv = stem(o.out) + "_loss.csv";
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "loading %s...\n", o.dataset.c_str());
  const SrData data = loadSrData(o.dataset);
  int train = 0, val = 0;
  for (const SrSequenceImages& s : data.sequences) (s.validation ? val : train)++;
  std::printf("%s: %s, %d x %d -> %d x %d, %d training and %d validation sequences of %d frames (loaded in %.0f s)\n",
              o.dataset.c_str(), data.scene.c_str(), data.config.coarse_grid, data.config.coarse_grid,
              data.config.fine_grid, data.config.fine_grid, train, val, data.config.frames,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::ostringstream csv;
  csv << lossCsvStart(o.loss_csv, "epoch,stage,train_loss,validation_error_mm,validation_max_mm,learning_rate,seconds",
                      o.config.resume);
  std::unique_ptr<Progress> bar;
  SrModel model = trainSr(
      data, o.config,
      [&](const SrEpochReport& r) {
        std::fprintf(stderr, "\n");
        std::printf("epoch %2d  loss %.4f  validation error %.3f mm (max %.1f mm)  lr %.1e  %.0f s\n", r.epoch,
                    r.train_loss, r.validation_error_mm, r.validation_max_mm, r.learning_rate, r.seconds);
        std::fflush(stdout);
        char row[256];
        std::snprintf(row, sizeof row, "%d,sr,%.6f,%.4f,%.3f,%.3g,%.1f\n", r.epoch, r.train_loss, r.validation_error_mm,
                      r.validation_max_mm, r.learning_rate, r.seconds);
        csv << row;
        writeFileAtomically(o.loss_csv, [&](std::ostream& out) { out << csv.str(); });
      },
      [&](long done, long total) {
        if (!bar) bar = std::make_unique<Progress>("train-sr " + data.scene, total);
        bar->update(done);
      });
  if (bar) bar->finish();
  model.notes["command"] = commandLine();
  model.save(o.out);
  std::printf("wrote %s (%ld parameters, validation error %s mm, %s s of training)\n", o.out.c_str(),
              model.numParameters(), model.notes["validation_error_mm"].c_str(), model.notes["train_seconds"].c_str());
  const std::string png = plotLossCurve(o.loss_csv);
  std::printf("wrote %s and %s\n", o.loss_csv.c_str(), png.c_str());
}

}  // namespace

Command addTrainSr(CLI::App& app) {
  auto o = std::make_shared<TrainSrOptions>();
  auto* cmd = app.add_subcommand("train-sr", "Train the geometry-image super-resolution network (gp dataset --scene)");
  SrTrainConfig& c = o->config;
  cmd->add_option("--dataset", o->dataset, "SR dataset directory")->required();
  cmd->add_option("--out", o->out, "model .h5")->required();
  cmd->add_option("--seed", c.seed, "seed of weights and sampling")->capture_default_str();
  cmd->add_option("--window", c.model.frames, "2N+1 input frames (1: the single-frame ablation)")->capture_default_str();
  cmd->add_option("--features", c.model.features, "channels C")->capture_default_str();
  cmd->add_option("--blocks", c.model.blocks, "MSFE blocks")->capture_default_str();
  cmd->add_flag("!--plain-dilated", c.model.msfe, "plain dilated convolutions instead of MSFE (the ablation)");
  cmd->add_flag("--causal", c.model.causal, "predict the newest frame of the window (no lag)");
  cmd->add_flag("--bicubic-base", c.model.bicubic_base, "residual over bicubic instead of bilinear upsampling");
  cmd->add_option("--epochs", c.epochs, "epochs")->capture_default_str();
  cmd->add_option("--iterations", c.iterations_per_epoch, "iterations per epoch")->capture_default_str();
  cmd->add_option("--batch", c.batch, "windows per minibatch")->capture_default_str();
  cmd->add_option("--lr", c.learning_rate, "Adam learning rate (halved at 50, 75 and 90 %)")->capture_default_str();
  cmd->add_option("--threads", c.threads, "LibTorch threads")->capture_default_str();
  cmd->add_option("--validation-stride", c.validation_stride, "validate on every k-th frame")->capture_default_str();
  cmd->add_option("--checkpoint-dir", c.checkpoint_dir, "checkpoints (default: <out>.ckpt)");
  cmd->add_flag("--resume", c.resume, "continue from the checkpoint");
  cmd->add_option("--loss-csv", o->loss_csv, "loss curve CSV (default: <out>_loss.csv; PNG beside it)");
  return {cmd, [o] { runTrainSr(*o); }};
}

}  // namespace gp::cli
