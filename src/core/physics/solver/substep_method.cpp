// The factory of the substep methods (substep_method.h).

#include "substep_method.h"

#include "newton_method.h"
#include "projective_method.h"
#include "vbd_method.h"
#include "xpbd_method.h"

namespace gp {

std::unique_ptr<SubstepMethod> makeSubstepMethod(const SolverConfig& config) {
  if (config.method == SolverMethod::kXpbd) return std::make_unique<XpbdMethod>();
  if (config.method == SolverMethod::kProjective) return std::make_unique<ProjectiveMethod>();
  if (config.method == SolverMethod::kVbd) return std::make_unique<VbdMethod>();
  return std::make_unique<NewtonMethod>();
}

}  // namespace gp
