#pragma once
// Internal to ClothSolver: the interface behind which each method (XPBD, projective, VBD, Newton) solves a substep
// of the state its driver owns (cloth_state.h), and the factory that picks one by SolverConfig::method.

#include <memory>
#include <vector>

#include "cloth_state.h"

namespace gp {

class SubstepMethod {
 public:
  SubstepMethod() = default;
  virtual ~SubstepMethod() = default;
  SubstepMethod(const SubstepMethod&) = delete;
  SubstepMethod& operator=(const SubstepMethod&) = delete;

  /// Builds what depends on the rest constraints (in their order) and on which vertices are free: called when the
  /// solver is made and whenever its pins change.
  virtual void build(const ClothState& state) = 0;
  /// After state.config's substeps or iterations changed (setQuality): what the last substep left (contact
  /// forces) is kept.
  virtual void qualityChanged(const ClothState& state) {}
  /// After the positions were set (ClothSolver::reset): what the method kept of the last substeps' geometry (VBD's
  /// self-contact sides) is forgotten.
  virtual void positionsReset() {}
  /// One substep of length h [s] ending at fraction u of the frame: state.P comes in as the inertial prediction
  /// (pinned vertices at their targets) and leaves as the substep's positions; the body is posed at u.
  virtual void substep(ClothState& state, double h, double u) = 0;
  /// After the frame's last substep, on state.X (the frame's positions; the velocities stay).
  virtual void endOfStep(ClothState& state) {}

  /// Whether the driver keeps pinned vertices out of the body before each substep (the implicit methods: a
  /// waistband pinned to the skinned body is inside the hips' capsules when a leg lifts, and its edges to the
  /// cloth pushed out of them tore; README, "Creases"). XPBD, the baseline, pins as it did.
  virtual bool pushesPinsOutOfBody() const { return true; }
  /// Per vertex: held with the body in the last substep (VBD and Newton with hold_pinched), or null if the method
  /// never holds.
  virtual const std::vector<char>* held() const { return nullptr; }
};

/// The method config.method names, with its own settings (config.xpbd, .projective, .vbd or .newton).
std::unique_ptr<SubstepMethod> makeSubstepMethod(const SolverConfig& config);

}  // namespace gp
