#include "garment_prediction/core/physics/cloth_material.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/yaml_file.h"

namespace gp {

void validateMaterial(const ClothMaterial& m) {
  auto require = [&](bool ok, const char* what) {
    if (!ok) throw InputError("material '" + m.name + "': " + what);
  };
  require(std::isfinite(m.density_kg_m2) && m.density_kg_m2 > 0, "density_kg_m2 must be positive");
  require(std::isfinite(m.stretch_compliance) && m.stretch_compliance >= 0, "stretch_compliance must be non-negative");
  require(std::isfinite(m.bend_stiffness_nm) && m.bend_stiffness_nm >= 0, "bend_stiffness_nm must be non-negative");
  require(std::isfinite(m.damping_per_s) && m.damping_per_s >= 0, "damping_per_s must be non-negative");
  require(std::isfinite(m.friction) && m.friction >= 0, "friction must be non-negative");
  require(std::isfinite(m.thickness_m) && m.thickness_m > 0, "thickness_m must be positive");
  require(std::isfinite(m.drag) && m.drag >= 0, "drag must be non-negative");
  require(std::isfinite(m.lift) && m.lift >= 0, "lift must be non-negative");
}

ClothMaterial loadMaterial(const std::string& presets_path, const std::string& name) {
  const YAML::Node root = loadYamlFile(presets_path, "material preset file");
  const YAML::Node node = root[name];
  if (!node || !node.IsMap()) throw FileError(presets_path + ": no material preset '" + name + "'");
  ClothMaterial m;
  m.name = name;
  try {
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      const double v = kv.second.as<double>();
      if (key == "density_kg_m2") m.density_kg_m2 = v;
      else if (key == "stretch_compliance") m.stretch_compliance = v;
      else if (key == "bend_stiffness_nm") m.bend_stiffness_nm = v;
      else if (key == "damping_per_s") m.damping_per_s = v;
      else if (key == "friction") m.friction = v;
      else if (key == "thickness_m") m.thickness_m = v;
      else if (key == "drag") m.drag = v;
      else if (key == "lift") m.lift = v;
      else throw FileError(presets_path + ": material '" + name + "' has unknown field '" + key + "'");
    }
  } catch (const YAML::Exception& e) {
    throw FileError(presets_path + ": material '" + name + "': " + e.what());
  }
  try {
    validateMaterial(m);
  } catch (const InputError& e) {
    throw FileError(presets_path + ": " + e.what());
  }
  return m;
}

}  // namespace gp
