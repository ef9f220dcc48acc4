// gp train-gcn: trains the subgraph GCN on a garment dataset (gp dataset) and writes the model, its loss curve
// (CSV and PNG) and checkpoints for --resume.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/gcn/gcn_trainer.h"
#include "garment_prediction/core/util/progress.h"

namespace gp::cli {
namespace {

struct TrainGcnOptions {
  std::string dataset, out, loss_csv, body = dataDir() + "/models/mannequin.h5";
  bool single_precision = false;
  double penetration_clearance_mm = 1000.0 * GcnTrainConfig().penetration_clearance_m;
  GcnTrainConfig config;
};

void runTrainGcn(TrainGcnOptions o) {
  if (o.config.checkpoint_dir.empty()) o.config.checkpoint_dir = stem(o.out) + ".ckpt";
  if (o.loss_csv.empty()) o.loss_csv = stem(o.out) + "_loss.csv";
  o.config.penetration_clearance_m = o.penetration_clearance_mm / 1000.0;
  const auto t0 = std::chrono::steady_clock::now();
  GcnDatasetOptions dopt;
  dopt.multiprecision = !o.single_precision;
  dopt.body_model_path = o.body;
  std::fprintf(stderr, "loading %s...\n", o.dataset.c_str());
  const GcnDataset data = loadGcnDataset(o.dataset, dopt);
  warnUnmarkedSequences(data);
  long train_frames = 0, val_frames = 0;
  for (const GcnSequence& s : data.sequences) (s.spec.validation ? val_frames : train_frames) += s.frames();
  std::printf("%s: %s, %d vertices (%s), %zu sequences: %ld training frames, %ld validation frames (loaded in %.0f s)\n",
              o.dataset.c_str(), data.garment_name.c_str(), static_cast<int>(data.garment.V.rows()),
              data.multiprecision ? "multi-precision" : "original mesh", data.sequences.size(), train_frames, val_frames,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::ostringstream csv;
  csv << lossCsvStart(o.loss_csv,
                      "epoch,stage,train_loss,validation_error_mm,validation_one_step_mm,learning_rate,seconds",
                      o.config.resume);
  std::unique_ptr<Progress> bar;
  GcnModel model = trainGcn(
      data, o.config,
      [&](const GcnEpochReport& r) {
        std::fprintf(stderr, "\n");
        std::printf("epoch %2d %-8s loss %.5f  validation error: rollout %.2f mm, one step %.2f mm  lr %.1e  %.0f s\n",
                    r.epoch, r.stage.c_str(), r.train_loss, r.validation_error_mm, r.validation_one_step_mm,
                    r.learning_rate, r.seconds);
        std::fflush(stdout);
        char row[256];
        std::snprintf(row, sizeof row, "%d,%s,%.6f,%.4f,%.4f,%.3g,%.1f\n", r.epoch, r.stage.c_str(), r.train_loss,
                      r.validation_error_mm, r.validation_one_step_mm, r.learning_rate, r.seconds);
        csv << row;
        writeFileAtomically(o.loss_csv, [&](std::ostream& out) { out << csv.str(); });
      },
      [&](long done, long total) {
        if (!bar) bar = std::make_unique<Progress>("train-gcn " + data.garment_name, total);
        bar->update(done);
      });
  if (bar) bar->finish();
  model.notes["dataset"] = o.dataset;
  model.notes["command"] = commandLine();
  saveGcnModel(model, o.out);
  std::printf("wrote %s (validation rollout error %s mm, %s s of training)\n", o.out.c_str(),
              model.notes["validation_error_mm"].c_str(), model.notes["train_seconds"].c_str());
  const std::string png = plotLossCurve(o.loss_csv);
  std::printf("wrote %s and %s\n", o.loss_csv.c_str(), png.c_str());
}

}  // namespace

Command addTrainGcn(CLI::App& app) {
  auto o = std::make_shared<TrainGcnOptions>();
  auto* cmd = app.add_subcommand("train-gcn", "Train the subgraph GCN on a garment dataset (gp dataset)");
  GcnTrainConfig& c = o->config;
  cmd->add_option("--dataset", o->dataset, "dataset directory")->required();
  cmd->add_option("--out", o->out, "model .h5")->required();
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  cmd->add_flag("--single-precision", o->single_precision, "train on the original mesh (baseline)");
  cmd->add_option("--seed", c.seed, "seed of weights, sampling and noise")->capture_default_str();
  cmd->add_option("--epochs", c.epochs, "one-step epochs")->capture_default_str();
  cmd->add_option("--iterations", c.iterations_per_epoch, "one-step iterations per epoch")->capture_default_str();
  cmd->add_option("--frames-per-batch", c.frames_per_batch, "frames per minibatch")->capture_default_str();
  cmd->add_option("--vertices-per-frame", c.vertices_per_frame, "vertex subgraphs per frame")->capture_default_str();
  cmd->add_option("--lr", c.learning_rate, "Adam learning rate (halved at 50 and 75 %)")->capture_default_str();
  cmd->add_option("--noise", c.state_noise_m, "state noise std [m], per vertex, axis and frame")->capture_default_str();
  cmd->add_option("--smooth-noise", c.state_noise_smooth_m,
                  "a smooth state noise field (a rollout's drift), each blob's offset std [m] (0: none)")
      ->capture_default_str();
  cmd->add_option("--smooth-noise-radius", c.state_noise_radius_m, "the smooth field's blob spread [m]")
      ->capture_default_str();
  cmd->add_option("--smooth-noise-blobs", c.state_noise_blobs, "blobs of the smooth field")->capture_default_str();
  cmd->add_option("--rollout-epochs", c.rollout_epochs, "unrolled fine-tuning epochs")->capture_default_str();
  cmd->add_option("--rollout-iterations", c.rollout_iterations_per_epoch, "unrolled iterations per epoch")
      ->capture_default_str();
  cmd->add_option("--rollout-steps", c.rollout_max_steps, "most unrolled steps")->capture_default_str();
  cmd->add_option("--latent", c.model.latent, "channels aggregated per subgraph")->capture_default_str();
  cmd->add_option("--encoder-hidden", c.model.encoder_hidden, "encoder hidden width")->capture_default_str();
  cmd->add_option("--decoder-hidden", c.model.decoder_hidden, "decoder hidden width")->capture_default_str();
  cmd->add_flag("!--absolute,--delta", c.model.delta_output,
               "predict r(t+1) itself (--absolute, default) or its change (--delta)");
  cmd->add_flag("--state,!--no-state", c.model.state_input,
                "the network sees its own state r(t), r(t-1) (--state) or not (--no-state, default; needs --absolute)");
  cmd->add_flag("--shape,!--no-shape", c.model.shape_input,
                "the body's betas join the pose code's input (--shape) or not (--no-shape)")
      ->capture_default_str();
  cmd->add_option("--embedding", c.model.vertex_embedding, "learned code per garment vertex, channels (0: none)")
      ->capture_default_str();
  cmd->add_option("--pose-code", c.model.pose_code, "width of the per-frame pose code (0: none)")->capture_default_str();
  cmd->add_option("--history", c.model.history_lags,
                  "lags [frames] of the recent-motion input of the pose code, e.g. 4,8,16,32,64 (none by default)")
      ->delimiter(',');
  cmd->add_option("--p", c.model.sampler.size_p, "subgraph size p")->capture_default_str();
  cmd->add_option("--alpha", c.model.sampler.alpha, "garment decay alpha")->capture_default_str();
  cmd->add_option("--beta", c.model.sampler.beta, "hop decay beta")->capture_default_str();
  cmd->add_option("--average", c.weight_average, "decay of the weights' running average, the model kept (0: none)")
      ->capture_default_str();
  cmd->add_option("--loss", c.loss, "per-vertex loss: squared (eq. 14, normalized) or charbonnier (distance in m)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, GcnLoss>{{"squared", GcnLoss::kSquared},
                                                                         {"charbonnier", GcnLoss::kCharbonnier}}))
      ->capture_default_str();
  cmd->add_option("--held-out-share", c.held_out_share,
                  "the paper's protocol: hold the last share of every training sequence out of training (0.2: 80/20; "
                  "scored by gp eval --training --held-out-share)")
      ->capture_default_str()->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("--share-loss,!--no-share-loss", c.original_share_loss,
                "weigh each vertex's loss by its share of the original garment (--share-loss) or not")
      ->capture_default_str();
  cmd->add_option("--penetration-weight", c.penetration_weight,
                  "weight of the penetration term: per vertex nearer the body than the clearance, the depth it lacks "
                  "[m] (0: none)")->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--penetration-clearance", o->penetration_clearance_mm, "the penetration term's clearance [mm]")
      ->capture_default_str()->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", c.threads, "LibTorch threads")->capture_default_str();
  cmd->add_option("--checkpoint-dir", c.checkpoint_dir, "checkpoints (default: <out>.ckpt)");
  cmd->add_flag("--resume", c.resume, "continue from the checkpoint");
  cmd->add_option("--loss-csv", o->loss_csv, "loss curve CSV (default: <out>_loss.csv; PNG beside it)");
  return {cmd, [o] { runTrainGcn(*o); }};
}

}  // namespace gp::cli
