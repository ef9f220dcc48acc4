// The factory of the substep methods (substep_method.h).

#include "substep_method.h"

#include "newton_method.h"
#include "projective_method.h"
#include "vbd_method.h"
#include "xpbd_method.h"

namespace gp {

std::unique_ptr<SubstepMethod> makeSubstepMethod(const SolverConfig& config) {
  switch (config.method) {
    case SolverMethod::kXpbd: return std::make_unique<XpbdMethod>(config.xpbd);
    case SolverMethod::kProjective: return std::make_unique<ProjectiveMethod>(config.projective);
    case SolverMethod::kVbd: return std::make_unique<VbdMethod>(config.vbd);
    case SolverMethod::kNewton: return std::make_unique<NewtonMethod>(config.newton);
  }
  return nullptr;
}

}  // namespace gp
