#pragma once
// A training run's checkpoint directory, shared by the GCN, SR and MLP trainers: model.h5 (the trainer writes it),
// optimizer.pt (LibTorch's Adam state) and state.txt (epochs done, seconds spent), each written under a temporary
// name and renamed, so an interrupted run leaves the last complete checkpoint.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <torch/torch.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

struct Checkpoint {
  std::string dir;
  std::string model_file = "model.h5";  ///< the model's name in dir (the MLP's is a LibTorch archive)
  std::string model() const { return dir + "/" + model_file; }
  std::string optimizer() const { return dir + "/optimizer.pt"; }
  std::string state() const { return dir + "/state.txt"; }

  /// Throws FileError unless a checkpoint to resume from exists.
  void requireResumable() const {
    if (dir.empty() || !std::filesystem::exists(state())) {
      throw FileError(dir + ": no checkpoint to resume from (state.txt missing)");
    }
  }

  /// Restores the optimizer and returns the epochs done and seconds spent.
  void restore(torch::optim::Optimizer& opt, int& epochs_done, double& seconds) const {
    torch::load(opt, optimizer());
    std::ifstream in(state());
    if (!(in >> epochs_done >> seconds)) throw FileError(state() + ": unreadable");
  }

  /// Writes model (through save_model, given the path), optimizer and state.
  void write(const std::function<void(const std::string&)>& save_model, torch::optim::Optimizer& opt, int epochs_done,
             double seconds) const {
    namespace fs = std::filesystem;
    fs::create_directories(dir);
    save_model(model());
    torch::save(opt, optimizer() + ".tmp");
    fs::rename(optimizer() + ".tmp", optimizer());
    {
      std::ofstream out(state() + ".tmp");
      out << epochs_done << ' ' << seconds << '\n';
    }
    fs::rename(state() + ".tmp", state());
  }
};

}  // namespace gp
