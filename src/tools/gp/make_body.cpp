// gp make-body: the procedural mannequin body model.

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "garment_prediction/core/body/mannequin.h"

namespace gp::cli {
namespace {

struct Options {
  std::string out, mesh_from;
  int vertices = 4000;
};

void makeBody(const Options& o) {
  gp::MannequinConfig config;
  config.target_vertices = o.vertices;
  const auto t0 = std::chrono::steady_clock::now();
  gp::BodyModel model;
  if (o.mesh_from.empty()) {
    std::fprintf(stderr, "building the mannequin (%d vertices)...\n", o.vertices);
    model = gp::buildMannequin(config);
  } else {
    std::fprintf(stderr, "building the mannequin on the mesh of %s...\n", o.mesh_from.c_str());
    const gp::BodyModel from = gp::loadBodyModel(o.mesh_from);
    model = gp::buildMannequinOn(gp::TriangleMesh{from.v_template, from.faces}, config);
  }
  const std::string& out = o.out;
  gp::saveBodyModel(model, out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d vertices, %d faces, %zu primitives, built in %.1f s\n", out.c_str(), model.numVertices(),
              static_cast<int>(model.faces.rows()), model.primitives.size(), s);
}

}  // namespace

Command addMakeBody(CLI::App& app) {
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("make-body", "Build the procedural mannequin body model (HDF5)");
  cmd->add_option("--out", o->out, "output .h5")->required();
  cmd->add_option("--vertices", o->vertices, "target vertex count")->capture_default_str();
  cmd->add_option("--mesh-from", o->mesh_from,
                  "keep this body model's mesh (no remeshing: its garments and models stay valid) and make the rest "
                  "again")->excludes(cmd->get_option("--vertices"));
  return {cmd, [o] { makeBody(*o); }};
}

}  // namespace gp::cli
