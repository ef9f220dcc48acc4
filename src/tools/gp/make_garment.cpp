// gp make-garment: a procedural garment fitted to the mannequin.

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/garment/garment_generator.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/util/error.h"

namespace gp::cli {
namespace {

void makeGarment(const std::string& style, const std::string& body_path, int vertices, const std::string& out) {
  gp::GarmentConfig config;
  config.style = gp::parseGarmentStyle(style);
  config.target_vertices = vertices > 0 ? vertices : gp::defaultGarmentVertices(config.style);
  const gp::BodyModel body = gp::loadBodyModel(body_path);
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "building %s (target %d vertices)...\n", style.c_str(), config.target_vertices);
  const gp::TriangleMesh mesh = gp::makeGarment(body, config);
  if (!gp::isManifoldOriented(mesh)) throw gp::InputError("generated garment is not manifold and oriented");
  gp::saveObj(mesh, out);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %d vertices, %d faces, %d boundary edges, mean edge %.1f mm, built in %.1f s\n", out.c_str(),
              static_cast<int>(mesh.V.rows()), static_cast<int>(mesh.F.rows()), gp::countBoundaryEdges(mesh),
              1000.0 * gp::meanEdgeLength(mesh), s);
}

}  // namespace

Command addMakeGarment(CLI::App& app) {
  struct Options {
    std::string style, body = defaultBody(), out;
    int vertices = 0;
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("make-garment", "Build a procedural garment fitted to the mannequin (OBJ)");
  cmd->add_option("--style", o->style, "long_sleeves | short_sleeves | trousers")->required();
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  cmd->add_option("--vertices", o->vertices, "target vertex count (default: the paper's for the style)");
  cmd->add_option("--out", o->out, "output .obj")->required();
  return {cmd, [o] { makeGarment(o->style, o->body, o->vertices, o->out); }};
}

}  // namespace gp::cli
