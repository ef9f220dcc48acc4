// The cloth solver's settings (solver_config.h).

#include "garment_prediction/core/physics/solver_config.h"

#include <cmath>
#include <string>
#include <utility>

#include "garment_prediction/core/util/error.h"

namespace gp {

void validateSolverConfig(const SolverConfig& c) {
  if (!(c.frame_dt_s > 0) || !std::isfinite(c.frame_dt_s)) throw InputError("solver: frame_dt_s must be positive");
  if (c.substeps < 1) throw InputError("solver: substeps must be at least 1");
  if (c.stretch_iterations < 1) throw InputError("solver: stretch_iterations must be at least 1");
  if (c.threads < 1) throw InputError("solver: threads must be at least 1");
  if (!c.gravity_m_s2.allFinite()) throw InputError("solver: gravity is not finite");
  if (!(c.air_density_kg_m3 >= 0)) throw InputError("solver: air_density_kg_m3 must be non-negative");
  const std::pair<double, const char*> rhos[] = {{c.projective.chebyshev_rho, "projective"}, {c.vbd.chebyshev_rho, "vbd"}};
  for (const auto& [rho, method] : rhos) {
    if (!(rho >= 0 && rho < 1)) throw InputError(std::string("solver: ") + method + ".chebyshev_rho must be in [0, 1)");
  }
  if (c.vbd.anderson_window < 0 || c.vbd.anderson_window > kMaxAndersonWindow) {
    throw InputError("solver: vbd.anderson_window must be in [0, " + std::to_string(kMaxAndersonWindow) + "]");
  }
  if (c.vbd.untangle_rounds < 0 || !(c.vbd.untangle_step_m > 0.0) || !std::isfinite(c.vbd.untangle_step_m)) {
    throw InputError("solver: vbd.untangle_rounds must not be negative and vbd.untangle_step_m must be > 0");
  }
  if (!(c.vbd.hold_release_stretch == 0.0 || c.vbd.hold_release_stretch > 1.0) ||
      !std::isfinite(c.vbd.hold_release_stretch)) {
    throw InputError("solver: vbd.hold_release_stretch must be 0 (always held) or more than 1");
  }
  if (!(c.vbd.self_thickness_m > 0) || !std::isfinite(c.vbd.self_thickness_m)) {
    throw InputError("solver: vbd.self_thickness_m must be positive");
  }
  if (!(c.vbd.self_stiffness_n_m >= 0) || !std::isfinite(c.vbd.self_stiffness_n_m)) {
    throw InputError("solver: vbd.self_stiffness_n_m must be non-negative");
  }
  for (const auto& [query, name] : {std::pair<double, const char*>{c.vbd.self_query_m, "self_query_m"},
                                     {c.vbd.self_edge_query_m, "self_edge_query_m"}}) {
    if (!(query >= c.vbd.self_thickness_m) || !std::isfinite(query)) {
      throw InputError(std::string("solver: vbd.") + name + " must be at least vbd.self_thickness_m");
    }
  }
  const std::pair<double, const char*> stiffnesses[] = {
      {c.projective.contact_stiffness_n_m, "projective"}, {c.vbd.contact_stiffness_n_m, "vbd"},
      {c.newton.contact_stiffness_n_m, "newton"}};
  for (const auto& [k, method] : stiffnesses) {
    if (!(k > 0) || !std::isfinite(k)) {
      throw InputError(std::string("solver: ") + method + ".contact_stiffness_n_m must be positive");
    }
  }
}

SolverMethod parseSolverMethod(const std::string& name) {
  if (name == "xpbd") return SolverMethod::kXpbd;
  if (name == "projective") return SolverMethod::kProjective;
  if (name == "vbd") return SolverMethod::kVbd;
  if (name == "newton") return SolverMethod::kNewton;
  throw InputError("solver: unknown method '" + name + "' (xpbd, projective, vbd, newton)");
}

const char* solverMethodName(SolverMethod method) {
  switch (method) {
    case SolverMethod::kXpbd: return "xpbd";
    case SolverMethod::kProjective: return "projective";
    case SolverMethod::kVbd: return "vbd";
    case SolverMethod::kNewton: return "newton";
  }
  return "?";
}

bool holdsPinched(const SolverConfig& config) {
  return (config.method == SolverMethod::kVbd && config.vbd.hold_pinched) ||
         (config.method == SolverMethod::kNewton && config.newton.hold_pinched);
}

}  // namespace gp
