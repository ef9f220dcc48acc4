// gp make-body: the procedural mannequin body model.

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "garment_prediction/core/body/mannequin.h"

namespace gp::cli {
namespace {

void makeBody(const std::string& out, int vertices) {
  gp::MannequinConfig config;
  config.target_vertices = vertices;
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "building the mannequin (%d vertices)...\n", vertices);
  const gp::BodyModel model = gp::buildMannequin(config);
  gp::saveBodyModel(model, out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d vertices, %d faces, %zu primitives, built in %.1f s\n", out.c_str(), model.numVertices(),
              static_cast<int>(model.faces.rows()), model.primitives.size(), s);
}

}  // namespace

Command addMakeBody(CLI::App& app) {
  auto o = std::make_shared<std::pair<std::string, int>>("", 4000);
  auto* cmd = app.add_subcommand("make-body", "Build the procedural mannequin body model (HDF5)");
  cmd->add_option("--out", o->first, "output .h5")->required();
  cmd->add_option("--vertices", o->second, "target vertex count")->capture_default_str();
  return {cmd, [o] { makeBody(o->first, o->second); }};
}

}  // namespace gp::cli
