#pragma once
// The gp subcommands that live in files of their own: each add* function registers its subcommand on `app` and
// returns what runs it when it was chosen on the command line.

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace gp {
class SmplBody;
struct GcnDataset;
}

namespace gp::cli {

using Command = std::pair<CLI::App*, std::function<void()>>;

/// The package's source directory (models/, config/, scripts/).
const std::string& dataDir();
/// Defaults shared by several subcommands: the shipped mannequin, the CMU joint map, CMU 01_01.
std::string defaultBody();
std::string defaultJointMap();
std::string defaultBvh();
/// A body model file opened as a posable body.
std::unique_ptr<SmplBody> openBody(const std::string& path);

/// Writes a benchmark CSV atomically and its PNG plot (time against error, scripts/plot_bench.py) beside it; the
/// CSV is kept if plotting fails, which is an error naming the plot.
void writeBench(const std::string& out_csv, const std::string& csv);

/// The command line gp was run with ("gp <subcommand> <options>"), for the provenance notes of what it writes.
const std::string& commandLine();

/// Says on stderr which of the dataset's sequences were made before the pre-roll marker (ClothSequence::
/// first_motion_frame): they are read from frame 0, their pre-roll trained on and scored.
void warnUnmarkedSequences(const GcnDataset& data);

/// The path without its extension.
std::string stem(const std::string& path);

/// The start of a loss-curve CSV: `header` and, when resuming, the rows an earlier run wrote to `path`.
std::string lossCsvStart(const std::string& path, const std::string& header, bool resume);

/// Plots a loss-curve CSV to <stem>.png (scripts/plot_loss.py) and returns the PNG's path; FileError if it fails.
std::string plotLossCurve(const std::string& csv_path);

/// Milliseconds since t0.
inline double elapsedMs(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Runs `f`, with another thread spinning on one core while it runs when `busy`: a ROS system is never idle, and
/// OpenMP's busy waiting made the simulator three times slower that way (design.md).
template <typename F>
void withOneCoreBusy(bool busy, F&& f) {
  std::atomic<bool> stop{false};
  std::thread spinner;
  if (busy) {
    spinner = std::thread([&stop] {
      volatile double x = 1.0;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  f();
  stop = true;
  if (spinner.joinable()) spinner.join();
}

Command addMakeBody(CLI::App& app);
Command addMakeGarment(CLI::App& app);
Command addBodyInfo(CLI::App& app);
Command addRetarget(CLI::App& app);
Command addSimulate(CLI::App& app);
Command addCompare(CLI::App& app);
Command addQuality(CLI::App& app);
Command addMultiprecision(CLI::App& app);
Command addDataset(CLI::App& app);
Command addTrainGcn(CLI::App& app);
Command addTrainMlp(CLI::App& app);
Command addTrainSr(CLI::App& app);
Command addEvalGcn(CLI::App& app);
/// gp eval on an SR dataset (eval_sr.cpp): true if `dir`'s plan is an SR plan.
bool isSrDataset(const std::string& dir);
/// models: the shipped one first (rows sr, sr_smoothed), then extras (rows sr_<file stem>).
void runEvalSr(const std::string& dataset, const std::vector<std::string>& models, int threads, bool busy_core,
               int fine_frames, const std::string& out);
/// Register `skin`, `sim` and `stream` on gp's `bench` subcommand.
Command addBenchSkin(CLI::App& bench);
Command addBenchSim(CLI::App& bench);
Command addBenchStream(CLI::App& bench);
Command addBenchTruth(CLI::App& bench);
Command addBenchProjection(CLI::App& bench);

}  // namespace gp::cli
