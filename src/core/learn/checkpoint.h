#pragma once
// A training run's checkpoint directory, shared by the GCN, SR and MLP trainers. Each checkpoint is a directory
// epoch-<N>/ (the model, model_file, the trainer writes it; optimizer.pt, LibTorch's Adam state; any file of the
// trainer's own) and state.txt names the last complete one (epochs done, seconds spent). state.txt is renamed into
// place after the epoch's files are all written, so a run interrupted at any point resumes from a whole checkpoint;
// the older epochs' directories are removed after it.

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include <torch/torch.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

struct Checkpoint {
  std::string dir;
  std::string model_file = "model.h5";  ///< the model's name in an epoch's directory

  std::string state() const { return dir + "/state.txt"; }
  /// The directory of the checkpoint after `epochs` epochs, and a file in it.
  std::string epochDir(int epochs) const { return dir + "/epoch-" + std::to_string(epochs); }
  std::string file(int epochs, const std::string& name) const { return epochDir(epochs) + "/" + name; }
  /// The last complete checkpoint's epochs and seconds; FileError if there is none or state.txt is unreadable.
  void readState(int& epochs_done, double& seconds) const {
    requireResumable();
    std::ifstream in(state());
    if (!(in >> epochs_done >> seconds) || epochs_done < 0) throw FileError(state() + ": unreadable");
  }
  /// The last complete checkpoint's model.
  std::string model() const {
    int epochs = 0;
    double seconds = 0.0;
    readState(epochs, seconds);
    return file(epochs, model_file);
  }

  /// Throws FileError unless a checkpoint to resume from exists.
  void requireResumable() const {
    if (dir.empty()) throw FileError("no checkpoint directory to resume from");
    if (!std::filesystem::exists(state())) throw FileError(dir + ": no checkpoint to resume from (state.txt missing)");
  }

  /// Restores the optimizer and returns the epochs done and seconds spent.
  void restore(torch::optim::Optimizer& opt, int& epochs_done, double& seconds) const {
    readState(epochs_done, seconds);
    const std::string path = file(epochs_done, "optimizer.pt");
    try {
      torch::load(opt, path);
    } catch (const c10::Error& e) {
      throw FileError(path + ": not the optimizer's state (" + e.what_without_backtrace() + ")");
    }
  }

  /// Writes the checkpoint after `epochs_done` epochs: save_files(epoch directory) the trainer's files (the model
  /// at file(epochs_done, model_file)), the optimizer, then state.txt; then removes the other epochs' directories.
  void write(const std::function<void(const std::string&)>& save_files, torch::optim::Optimizer& opt, int epochs_done,
             double seconds) const {
    namespace fs = std::filesystem;
    const std::string epoch_dir = epochDir(epochs_done);
    try {
      fs::remove_all(epoch_dir);  // (left by a write that was interrupted)
      fs::create_directories(epoch_dir);
      save_files(epoch_dir);
      torch::save(opt, file(epochs_done, "optimizer.pt"));
      {
        std::ofstream out(state() + ".tmp");
        out << epochs_done << ' ' << seconds << '\n';
        if (!out.flush()) throw FileError(state() + ".tmp: cannot write");
      }
      fs::rename(state() + ".tmp", state());
      for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind("epoch-", 0) == 0 && entry.path().string() != epoch_dir) fs::remove_all(entry.path());
      }
    } catch (const fs::filesystem_error& e) {
      throw FileError(dir + ": cannot write the checkpoint (" + e.what() + ")");
    } catch (const c10::Error& e) {
      throw FileError(dir + ": cannot write the optimizer's state (" + e.what_without_backtrace() + ")");
    }
  }
};

}  // namespace gp
