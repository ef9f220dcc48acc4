#pragma once
// Opening the body's own interpenetration before cloth meets it: a capsule mannequin's lowered arm sinks into its
// torso (the mannequin's upper arm, 5 cm in radius, hangs 4 cm inside the torso's side), and the cloth between
// them has no place to be: it is pinched and torn. Learned simulators move such arms apart in preprocessing (HOOD,
// Grigorev et al. 2023); here each shoulder of a pose is turned outward, about the axis across the arm and the
// body's side, by the least angle that keeps the arm's primitives a clearance outside the trunk's. The result is a
// function of the pose alone (smooth where the pose is), so the same pose always becomes the same body.

#include <array>
#include <vector>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp {

struct ArmClearanceConfig {
  double clearance_m = 0.012;    ///< the gap kept between arm and trunk primitives [m], >= 0 (0: off)
  double max_angle_rad = 0.6;    ///< the most a shoulder is opened [rad] (a pose needing more keeps this)
  int bisection_steps = 14;      ///< the angle's bisection (0.6 rad / 2^14: 0.04 mrad)
};

/// Smallest gap between the arm primitives (upper arm, forearm, hand) on `side` (0 left, 1 right) and the trunk
/// primitives (torso, hips) at `pose` [m], negative where they overlap, taken along the arm's axes where they are
/// clear of the trunk by `clearance_m` in the rest pose (the T-pose: the arm's root joins the trunk at the
/// shoulder in every pose); +inf for a body without primitives.
double armTrunkGap(const SmplBody& body, const SmplPose& pose, int side, double clearance_m);

/// `pose` with each shoulder opened so that armTrunkGap >= config.clearance_m (unchanged where it already is,
/// and for bodies without primitives, e.g. a real SMPL); `opened_rad`, if given, gets the angle added per side.
SmplPose separateArms(const SmplBody& body, const SmplPose& pose, const ArmClearanceConfig& config,
                      std::array<double, 2>* opened_rad = nullptr);

/// The legs' counterpart: a broad body's knees and thighs close on each other in a standing pose, and the two
/// trouser legs' inner sides between them have no room (the trousers on the training plan's shape 0 tore there).
struct LegClearanceConfig {
  double clearance_m = 0.0;      ///< the gap kept between the left and right legs' primitives [m], >= 0 (0: off)
  double max_angle_rad = 0.3;    ///< the most each hip is opened [rad]
  int bisection_steps = 14;
};

/// Smallest gap between the left leg's primitives (thigh, shin, foot) and the right leg's at `pose` [m], over the
/// samples along the left leg's axes clear of the right leg by `clearance_m` at rest; +inf without primitives.
double legGap(const SmplBody& body, const SmplPose& pose, double clearance_m);

/// `pose` with both hips opened outward by the same least angle (`opened_rad`, if given) so that
/// legGap >= config.clearance_m; unchanged where it already is and for bodies without primitives.
SmplPose separateLegs(const SmplBody& body, const SmplPose& pose, const LegClearanceConfig& config,
                      double* opened_rad = nullptr);

/// The opening a garment's truth gives every pose (SceneConfig::arm_clearance_m, leg_clearance_m), and so the
/// opening every model trained on that truth gives the poses it is fed (GcnModel::limbs): the body it predicts
/// for is the body the cloth met.
struct LimbClearance {
  double arm_m = 0.0;  ///< separateArms' clearance [m]; 0: the arms as they are
  double leg_m = 0.0;  ///< separateLegs' clearance [m]; 0: the legs as they are
  bool any() const { return arm_m > 0 || leg_m > 0; }
};

/// `pose` with the arms, then the legs, opened by `limbs` (separateArms, separateLegs, each at its config's other
/// defaults) for `body` at its current shape, what the body's shape allows made once: open() allocates nothing.
/// Make a new one after the body's shape changes. Throws InputError on a negative or non-finite clearance.
class LimbOpener {
 public:
  LimbOpener(const SmplBody& body, const LimbClearance& limbs);
  SmplPose open(const SmplPose& pose) const;

 private:
  const SmplBody& body_;
  LimbClearance limbs_;
  std::vector<BodyPrimitive> primitives_;  ///< shaped; empty: nothing to open
  std::array<std::vector<double>, 2> arm_rest_gaps_;
  std::vector<double> leg_rest_gaps_;
};

/// LimbOpener(body, limbs).open(pose).
SmplPose openLimbs(const SmplBody& body, const SmplPose& pose, const LimbClearance& limbs);

}  // namespace gp
