// gp: the package's command-line tool. One subcommand per job, each in its own file under gp/ (commands.h);
// every one has --help, fails with a one-line error and a non-zero exit on bad input, and writes files atomically.

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <CLI/CLI.hpp>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "gp/commands.h"

#ifndef GP_DATA_DIR
#define GP_DATA_DIR "."
#endif

namespace {
const std::string kDataDir = GP_DATA_DIR;
}  // namespace

const std::string& gp::cli::dataDir() { return kDataDir; }
std::string gp::cli::defaultBody() { return kDataDir + "/models/mannequin.h5"; }
std::string gp::cli::defaultJointMap() { return kDataDir + "/config/joint_maps/cmu.yaml"; }
std::string gp::cli::defaultBvh() { return "/usr/share/assimp/models/BVH/01_01.bvh"; }

std::unique_ptr<gp::SmplBody> gp::cli::openBody(const std::string& path) {
  return std::make_unique<gp::SmplBody>(std::make_shared<const gp::BodyModel>(gp::loadBodyModel(path)));
}

void gp::cli::warnUnmarkedSequences(const GcnDataset& data) {
  std::string names;
  int count = 0;
  for (const GcnSequence& s : data.sequences) {
    if (s.first_motion_frame_recorded) continue;
    names += (count++ ? ", " : "") + s.spec.name;
  }
  if (count > 0) {
    std::fprintf(stderr, "%s: %d sequences made before the pre-roll marker (%s): read from frame 0, their pre-roll "
                 "trained on and scored\n", data.dir.c_str(), count, names.c_str());
  }
}

std::string gp::cli::stem(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  const size_t slash = path.find_last_of('/');
  return dot == std::string::npos || (slash != std::string::npos && dot < slash) ? path : path.substr(0, dot);
}

std::string gp::cli::lossCsvStart(const std::string& path, const std::string& header, bool resume) {
  std::ostringstream csv;
  csv << header << '\n';
  // A resumed run keeps the rows of the epochs it does not repeat.
  if (resume && std::filesystem::exists(path)) {
    std::ifstream old(path);
    std::string line;
    std::getline(old, line);
    while (std::getline(old, line)) csv << line << '\n';
  }
  return csv.str();
}

std::string gp::cli::plotLossCurve(const std::string& csv_path) {
  const std::string png = stem(csv_path) + ".png";
  const std::string cmd = "/usr/bin/python3 '" + dataDir() + "/scripts/plot_loss.py' '" + csv_path + "' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) throw gp::FileError(png + ": plotting failed (needs python3-matplotlib)");
  return png;
}

void gp::cli::writeBench(const std::string& out_csv, const std::string& csv) {
  gp::writeFileAtomically(out_csv, [&](std::ostream& out) { out << csv; });
  std::printf("wrote %s\n", out_csv.c_str());
  const size_t dot = out_csv.find_last_of('.');
  const std::string png = (dot == std::string::npos ? out_csv : out_csv.substr(0, dot)) + ".png";
  const std::string cmd = "/usr/bin/python3 '" + kDataDir + "/scripts/plot_bench.py' '" + out_csv + "' '" + png + "'";
  if (std::system(cmd.c_str()) != 0) throw gp::FileError(png + ": plotting failed (needs python3-matplotlib)");
  std::printf("wrote %s\n", png.c_str());
}

namespace {
std::string g_command_line;
}

const std::string& gp::cli::commandLine() { return g_command_line; }

int main(int argc, char** argv) {
  g_command_line = "gp";
  for (int i = 1; i < argc; ++i) g_command_line += std::string(" ") + argv[i];
  CLI::App app{"gp: garment_prediction's command-line tool"};
  app.require_subcommand(1);
  auto* bench = app.add_subcommand("bench", "Benchmarks (time against error), CSV output");
  bench->require_subcommand(1);
  using namespace gp::cli;
  const std::vector<Command> commands = {
      addMakeBody(app),      addMakeGarment(app), addBodyInfo(app),     addRetarget(app),   addSimulate(app), addCompare(app), addQuality(app),
      addMultiprecision(app), addDataset(app),    addTrainGcn(app),     addTrainMlp(app),   addTrainSr(app),
      addEvalGcn(app),       addBenchSkin(*bench), addBenchSim(*bench), addBenchStream(*bench),
      addBenchTruth(*bench), addBenchProjection(*bench)};
  CLI11_PARSE(app, argc, argv);
  try {
    for (const auto& [cmd, run] : commands) {
      if (*cmd) run();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gp: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
