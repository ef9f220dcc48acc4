// The solver's settings in YAML (solver_config_yaml.h).

#include "garment_prediction/core/physics/solver_config_yaml.h"

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

/// Each entry of the map `block` (the method `method`'s) given to read(field, value), which returns false for an
/// unknown field.
template <class Read>
void readBlock(const YAML::Node& block, const std::string& method, const std::string& file, const Read& read) {
  if (!block.IsMap()) throw FileError(file + ": '" + method + "' must be a map of its settings");
  for (const auto& kv : block) {
    const std::string field = kv.first.as<std::string>();
    if (!read(field, kv.second)) throw FileError(file + ": unknown key '" + method + "." + field + "'");
  }
}

}  // namespace

void emitMethodConfigs(YAML::Emitter& out, const SolverConfig& c) {
  out << YAML::Key << "xpbd" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "long_range_attachments" << YAML::Value << c.xpbd.long_range_attachments;
  out << YAML::EndMap;
  out << YAML::Key << "projective" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "chebyshev_rho" << YAML::Value << c.projective.chebyshev_rho;
  out << YAML::Key << "contact_stiffness_n_m" << YAML::Value << c.projective.contact_stiffness_n_m;
  out << YAML::EndMap;
  out << YAML::Key << "vbd" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "chebyshev_rho" << YAML::Value << c.vbd.chebyshev_rho;
  out << YAML::Key << "contact_stiffness_n_m" << YAML::Value << c.vbd.contact_stiffness_n_m;
  out << YAML::Key << "coarse_correction" << YAML::Value << c.vbd.coarse_correction;
  out << YAML::Key << "anderson_window" << YAML::Value << c.vbd.anderson_window;
  out << YAML::Key << "hold_pinched" << YAML::Value << c.vbd.hold_pinched;
  out << YAML::Key << "hold_release_stretch" << YAML::Value << c.vbd.hold_release_stretch;
  out << YAML::Key << "self_collision" << YAML::Value << c.vbd.self_collision;
  out << YAML::Key << "self_thickness_m" << YAML::Value << c.vbd.self_thickness_m;
  out << YAML::Key << "self_stiffness_n_m" << YAML::Value << c.vbd.self_stiffness_n_m;
  out << YAML::Key << "self_query_m" << YAML::Value << c.vbd.self_query_m;
  out << YAML::Key << "self_edge_query_m" << YAML::Value << c.vbd.self_edge_query_m;
  out << YAML::Key << "untangle_rounds" << YAML::Value << c.vbd.untangle_rounds;
  out << YAML::Key << "untangle_step_m" << YAML::Value << c.vbd.untangle_step_m;
  out << YAML::EndMap;
  out << YAML::Key << "newton" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "contact_stiffness_n_m" << YAML::Value << c.newton.contact_stiffness_n_m;
  out << YAML::Key << "hold_pinched" << YAML::Value << c.newton.hold_pinched;
  out << YAML::EndMap;
}

bool readMethodConfigKey(const std::string& key, const YAML::Node& v, const std::string& file, SolverConfig& c) {
  if (key == "xpbd") {
    readBlock(v, key, file, [&](const std::string& field, const YAML::Node& x) {
      if (field == "long_range_attachments") c.xpbd.long_range_attachments = x.as<bool>();
      else return false;
      return true;
    });
  } else if (key == "projective") {
    readBlock(v, key, file, [&](const std::string& field, const YAML::Node& x) {
      if (field == "chebyshev_rho") c.projective.chebyshev_rho = x.as<double>();
      else if (field == "contact_stiffness_n_m") c.projective.contact_stiffness_n_m = x.as<double>();
      else return false;
      return true;
    });
  } else if (key == "vbd") {
    readBlock(v, key, file, [&](const std::string& field, const YAML::Node& x) {
      if (field == "chebyshev_rho") c.vbd.chebyshev_rho = x.as<double>();
      else if (field == "contact_stiffness_n_m") c.vbd.contact_stiffness_n_m = x.as<double>();
      else if (field == "coarse_correction") c.vbd.coarse_correction = x.as<bool>();
      else if (field == "anderson_window") c.vbd.anderson_window = x.as<int>();
      else if (field == "hold_pinched") c.vbd.hold_pinched = x.as<bool>();
      else if (field == "hold_release_stretch") c.vbd.hold_release_stretch = x.as<double>();
      else if (field == "self_collision") c.vbd.self_collision = x.as<bool>();
      else if (field == "self_thickness_m") c.vbd.self_thickness_m = x.as<double>();
      else if (field == "self_query_m") c.vbd.self_query_m = x.as<double>();
      else if (field == "self_stiffness_n_m") c.vbd.self_stiffness_n_m = x.as<double>();
      else if (field == "self_edge_query_m") c.vbd.self_edge_query_m = x.as<double>();
      else if (field == "untangle_rounds") c.vbd.untangle_rounds = x.as<int>();
      else if (field == "untangle_step_m") c.vbd.untangle_step_m = x.as<double>();
      else return false;
      return true;
    });
  } else if (key == "newton") {
    readBlock(v, key, file, [&](const std::string& field, const YAML::Node& x) {
      if (field == "contact_stiffness_n_m") c.newton.contact_stiffness_n_m = x.as<double>();
      else if (field == "hold_pinched") c.newton.hold_pinched = x.as<bool>();
      else return false;
      return true;
    });
  } else if (key == "chebyshev_rho") {  // the flat keys of before the split
    c.projective.chebyshev_rho = c.vbd.chebyshev_rho = v.as<double>();
  } else if (key == "contact_stiffness_n_m") {
    c.projective.contact_stiffness_n_m = c.vbd.contact_stiffness_n_m = c.newton.contact_stiffness_n_m = v.as<double>();
  } else if (key == "coarse_correction") {
    c.vbd.coarse_correction = v.as<bool>();
  } else if (key == "anderson_window") {
    c.vbd.anderson_window = v.as<int>();
  } else if (key == "hold_pinched") {
    c.vbd.hold_pinched = c.newton.hold_pinched = v.as<bool>();
  } else if (key == "long_range_attachments") {
    c.xpbd.long_range_attachments = v.as<bool>();
  } else {
    return false;
  }
  return true;
}

}  // namespace gp
