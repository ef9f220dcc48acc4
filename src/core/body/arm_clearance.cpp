#include "garment_prediction/core/body/arm_clearance.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
constexpr int kShoulder[2] = {16, 17};  // SMPL's left and right shoulders
constexpr int kHip[2] = {1, 2};         // and hips
constexpr int kAxisSamples = 9;         // points along a limb primitive's axis where its gap is taken

bool isArm(BodyRegion r) { return r == BodyRegion::kUpperArm || r == BodyRegion::kForearm || r == BodyRegion::kHand; }
bool isTrunk(BodyRegion r) { return r == BodyRegion::kTorso || r == BodyRegion::kHips; }
bool isLeg(BodyRegion r) { return r == BodyRegion::kThigh || r == BodyRegion::kShin || r == BodyRegion::kFoot; }

/// Whether joint j hangs below `root` in the kinematic tree (or is it).
bool below(const BodyModel& model, int j, int root) {
  for (; j >= 0; j = model.parents[j]) {
    if (j == root) return true;
  }
  return false;
}

/// Which primitives a limb is, and which it is kept apart from.
struct LimbPair {
  int root;                                  ///< the limb's joint: the primitives of its regions below it
  bool (*limb_region)(BodyRegion);
  std::function<bool(const BodyPrimitive&)> other;
};

LimbPair armPair(const BodyModel&, int side) {
  return {kShoulder[side], isArm, [](const BodyPrimitive& p) { return isTrunk(p.region); }};
}

LimbPair legPair(const BodyModel& model, int side) {
  const int other_hip = kHip[1 - side];
  return {kHip[side], isLeg, [&model, other_hip](const BodyPrimitive& p) {
            return isLeg(p.region) && below(model, p.joint, other_hip);
          }};
}

/// f(k, gap) for each sample k along the axes of the limb's primitives: its gap to the other primitives [m], posed
/// by `skeleton` (nullptr: the rest pose, the T-pose).
template <class F>
void forEachSampleGap(const BodyModel& model, const std::vector<BodyPrimitive>& primitives, const Skeleton* skeleton,
                      const LimbPair& pair, F&& f) {
  auto posed = [&](int joint, const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return skeleton ? Eigen::Vector3d(skeleton->skinning[joint] * x) : x;
  };
  size_t k = 0;
  for (const BodyPrimitive& limb : primitives) {
    if (!pair.limb_region(limb.region) || !below(model, limb.joint, pair.root)) continue;
    const Eigen::Vector3d a = posed(limb.joint, limb.a_m), b = posed(limb.joint, limb.b_m);
    for (int s = 0; s < kAxisSamples; ++s) {
      const double t = s / (kAxisSamples - 1.0);
      const Eigen::Vector3d p = a + t * (b - a);
      const double r = limb.ra_m + t * (limb.rb_m - limb.ra_m);
      double gap = std::numeric_limits<double>::infinity();
      for (const BodyPrimitive& other : primitives) {
        if (!pair.other(other)) continue;
        gap = std::min(gap, roundConeDistance(p, posed(other.joint, other.a_m), posed(other.joint, other.b_m),
                                              other.ra_m, other.rb_m) - r);
      }
      f(k++, gap);
    }
  }
}

std::vector<double> restGaps(const BodyModel& model, const std::vector<BodyPrimitive>& primitives,
                             const LimbPair& pair) {
  std::vector<double> gaps;
  forEachSampleGap(model, primitives, nullptr, pair, [&](size_t, double gap) { gaps.push_back(gap); });
  return gaps;
}

/// The smallest gap at `skeleton` over the samples that are clear of the trunk at rest by `clearance_m` (the arm's
/// root joins the trunk at the shoulder in every pose: no turn opens that).
double gapAt(const BodyModel& model, const std::vector<BodyPrimitive>& primitives, const Skeleton& skeleton,
             const LimbPair& pair, const std::vector<double>& rest_gaps, double clearance_m) {
  double gap = std::numeric_limits<double>::infinity();
  forEachSampleGap(model, primitives, &skeleton, pair, [&](size_t k, double g) {
    if (rest_gaps[k] >= clearance_m) gap = std::min(gap, g);
  });
  return gap;
}

/// `pose` with joint j turned by `angle` about the world axis `axis` (through the joint).
SmplPose turnedJoint(const SmplPose& pose, const Skeleton& skeleton, const BodyModel& model, int j,
                     const Eigen::Vector3d& axis, double angle) {
  SmplPose out = pose;
  const Eigen::Matrix3d parent = skeleton.world_T_joint[model.parents[j]].linear();
  const Eigen::Matrix3d local = axisAngleToMatrix(pose.pose_rad.segment<3>(3 * j));
  const Eigen::Matrix3d turn = axisAngleToMatrix(angle * axis);
  out.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(parent.transpose() * turn * parent * local);
  return out;
}
/// The least angle in [0, max_rad] (to the bisection's resolution) at which gapOf(angle) >= clearance_m, the gap
/// growing with the angle; max_rad if none.
template <class GapOf>
double leastOpening(const GapOf& gapOf, double clearance_m, double max_rad, int bisection_steps) {
  double lo = 0.0, hi = max_rad;
  if (gapOf(hi) < clearance_m) return hi;
  for (int s = 0; s < bisection_steps; ++s) {
    const double mid = 0.5 * (lo + hi);
    (gapOf(mid) >= clearance_m ? hi : lo) = mid;
  }
  return hi;
}

/// separateArms on the shaped primitives with each side's rest gaps.
SmplPose openArms(const SmplBody& body, const std::vector<BodyPrimitive>& primitives,
                  const std::array<std::vector<double>, 2>& rest_gaps, const SmplPose& pose,
                  const ArmClearanceConfig& config, std::array<double, 2>* opened_rad) {
  SmplPose out = pose;
  for (int side = 0; side < 2; ++side) {
    const Skeleton skeleton = body.skeleton(out);
    const LimbPair pair = armPair(body.model(), side);
    auto gap = [&](const Skeleton& s) {
      return gapAt(body.model(), primitives, s, pair, rest_gaps[side], config.clearance_m);
    };
    if (gap(skeleton) >= config.clearance_m) continue;
    // Outward: the body's side (the root's x axis, SMPL's left is +x) across the arm's direction; the turn about
    // arm x outward moves the elbow toward it.
    const int elbow = kShoulder[side] + 2;
    const Eigen::Vector3d arm = (skeleton.jointPosition(elbow) - skeleton.jointPosition(kShoulder[side])).normalized();
    const Eigen::Vector3d outward = (side == 0 ? 1.0 : -1.0) * skeleton.world_T_joint[0].linear().col(0);
    const Eigen::Vector3d axis = arm.cross(outward);
    if (axis.norm() < 1e-6) continue;  // the arm points straight out: turning cannot open it
    const Eigen::Vector3d k = axis.normalized();
    auto gapOf = [&](double angle) {
      return gap(body.skeleton(turnedJoint(out, skeleton, body.model(), kShoulder[side], k, angle)));
    };
    const double angle = leastOpening(gapOf, config.clearance_m, config.max_angle_rad, config.bisection_steps);
    out = turnedJoint(out, skeleton, body.model(), kShoulder[side], k, angle);
    if (opened_rad) (*opened_rad)[side] = angle;
  }
  return out;
}

/// separateLegs on the shaped primitives with the left leg's rest gaps.
SmplPose openLegs(const SmplBody& body, const std::vector<BodyPrimitive>& primitives,
                  const std::vector<double>& rest_gaps, const SmplPose& pose, const LegClearanceConfig& config,
                  double* opened_rad) {
  const LimbPair pair = legPair(body.model(), 0);
  const Skeleton skeleton = body.skeleton(pose);
  // Each hip about the axis across its thigh and the body's side (the root's x axis, SMPL's left is +x).
  std::array<Eigen::Vector3d, 2> axes;
  for (int side = 0; side < 2; ++side) {
    const Eigen::Vector3d thigh =
        (skeleton.jointPosition(kHip[side] + 3) - skeleton.jointPosition(kHip[side])).normalized();
    const Eigen::Vector3d outward = (side == 0 ? 1.0 : -1.0) * skeleton.world_T_joint[0].linear().col(0);
    const Eigen::Vector3d axis = thigh.cross(outward);
    if (axis.norm() < 1e-6) return pose;  // a thigh points straight sideways: turning cannot open it
    axes[side] = axis.normalized();
  }
  auto opened = [&](double angle) {
    const SmplPose left = turnedJoint(pose, skeleton, body.model(), kHip[0], axes[0], angle);
    return turnedJoint(left, skeleton, body.model(), kHip[1], axes[1], angle);
  };
  auto gapOf = [&](double angle) {
    return gapAt(body.model(), primitives, body.skeleton(opened(angle)), pair, rest_gaps, config.clearance_m);
  };
  if (gapOf(0.0) >= config.clearance_m) return pose;
  const double angle = leastOpening(gapOf, config.clearance_m, config.max_angle_rad, config.bisection_steps);
  if (opened_rad) *opened_rad = angle;
  return opened(angle);
}
}  // namespace

double armTrunkGap(const SmplBody& body, const SmplPose& pose, int side, double clearance_m) {
  if (body.model().primitives.empty()) return std::numeric_limits<double>::infinity();
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  const LimbPair pair = armPair(body.model(), side);
  return gapAt(body.model(), primitives, body.skeleton(pose), pair, restGaps(body.model(), primitives, pair),
               clearance_m);
}

SmplPose separateArms(const SmplBody& body, const SmplPose& pose, const ArmClearanceConfig& config,
                      std::array<double, 2>* opened_rad) {
  if (opened_rad) *opened_rad = {0.0, 0.0};
  if (body.model().primitives.empty() || !(config.clearance_m > 0)) return pose;
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  const std::array<std::vector<double>, 2> rest_gaps = {restGaps(body.model(), primitives, armPair(body.model(), 0)),
                                                        restGaps(body.model(), primitives, armPair(body.model(), 1))};
  return openArms(body, primitives, rest_gaps, pose, config, opened_rad);
}

double legGap(const SmplBody& body, const SmplPose& pose, double clearance_m) {
  if (body.model().primitives.empty()) return std::numeric_limits<double>::infinity();
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  const LimbPair pair = legPair(body.model(), 0);
  return gapAt(body.model(), primitives, body.skeleton(pose), pair, restGaps(body.model(), primitives, pair),
               clearance_m);
}

SmplPose separateLegs(const SmplBody& body, const SmplPose& pose, const LegClearanceConfig& config,
                      double* opened_rad) {
  if (opened_rad) *opened_rad = 0.0;
  if (body.model().primitives.empty() || !(config.clearance_m > 0)) return pose;
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  return openLegs(body, primitives, restGaps(body.model(), primitives, legPair(body.model(), 0)), pose, config,
                  opened_rad);
}

LimbOpener::LimbOpener(const SmplBody& body, const LimbClearance& limbs) : body_(body), limbs_(limbs) {
  if (!(limbs.arm_m >= 0 && limbs.leg_m >= 0) || !std::isfinite(limbs.arm_m + limbs.leg_m)) {
    throw InputError("limb clearance: the arms' and legs' gaps must be finite and non-negative");
  }
  if (body.model().primitives.empty() || !limbs.any()) return;
  primitives_ = shapedPrimitives(body.model().primitives, body.betas());
  for (int side = 0; side < 2; ++side) arm_rest_gaps_[side] = restGaps(body.model(), primitives_, armPair(body.model(), side));
  leg_rest_gaps_ = restGaps(body.model(), primitives_, legPair(body.model(), 0));
}

SmplPose LimbOpener::open(const SmplPose& pose) const {
  if (primitives_.empty()) return pose;
  SmplPose out = pose;
  if (limbs_.arm_m > 0) {
    ArmClearanceConfig c;
    c.clearance_m = limbs_.arm_m;
    out = openArms(body_, primitives_, arm_rest_gaps_, out, c, nullptr);
  }
  if (limbs_.leg_m > 0) {
    LegClearanceConfig c;
    c.clearance_m = limbs_.leg_m;
    out = openLegs(body_, primitives_, leg_rest_gaps_, out, c, nullptr);
  }
  return out;
}

SmplPose openLimbs(const SmplBody& body, const SmplPose& pose, const LimbClearance& limbs) {
  return LimbOpener(body, limbs).open(pose);
}

}  // namespace gp
