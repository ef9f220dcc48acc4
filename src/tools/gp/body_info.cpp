// gp body-info: load a body model, check it, summarize it.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp::cli {
namespace {

void bodyInfo(const std::string& path) {
  const gp::BodyModel m = gp::loadBodyModel(path);
  const gp::SmplBody body(std::make_shared<const gp::BodyModel>(m));
  const auto& J = body.restJoints();
  std::printf("%s: %d vertices, %d faces, pose blend shapes: %s, primitives: %zu\n", path.c_str(), m.numVertices(),
              static_cast<int>(m.faces.rows()), m.hasPoseBlendShapes() ? "yes" : "no", m.primitives.size());
  std::printf("height %.3f m, pelvis at (%.3f, %.3f, %.3f) m\n",
              m.v_template.col(1).maxCoeff() - m.v_template.col(1).minCoeff(), J(0, 0), J(0, 1), J(0, 2));
}

}  // namespace

Command addBodyInfo(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("body-info", "Load a body model, check it, and print a summary");
  cmd->add_option("--model", *path, "body model .h5")->required();
  return {cmd, [path] { bodyInfo(*path); }};
}

}  // namespace gp::cli
