// Newton, still in the transitional class (cloth_solver_projective.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "cloth_solver_projective.h"
#include "solver/cloth_state.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

void ImplicitMethods::build(const ClothState& state) {
  pd_ = std::make_unique<ImplicitState>();
  ImplicitState& pd = *pd_;
  buildImplicitSystem(state, pd);
  // Both minimise one energy with one contact model (contact_planes.h).
  initContactPlanes(state, pd.k_edge, state.config.contact_stiffness_n_m, pd.contact);
  buildNewton(state);
}

void ImplicitMethods::substep(ClothState& state, double h, double u) { solveNewton(state, h, u); }

const std::vector<char>* ImplicitMethods::held() const { return &pd_->contact.held; }

}  // namespace gp
