#include "garment_prediction/core/body/arm_clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/rotation.h"

namespace gp {

namespace {
constexpr int kShoulder[2] = {16, 17};  // SMPL's left and right shoulders
constexpr int kAxisSamples = 9;         // points along an arm primitive's axis where its gap is taken

bool isArm(BodyRegion r) { return r == BodyRegion::kUpperArm || r == BodyRegion::kForearm || r == BodyRegion::kHand; }
bool isTrunk(BodyRegion r) { return r == BodyRegion::kTorso || r == BodyRegion::kHips; }

/// Whether joint j hangs below `shoulder` in the kinematic tree (or is it).
bool below(const BodyModel& model, int j, int shoulder) {
  for (; j >= 0; j = model.parents[j]) {
    if (j == shoulder) return true;
  }
  return false;
}

/// The gap to the trunk of each sample along the axes of the arm primitives on `side` [m], posed by `skeleton`
/// (nullptr: the rest pose, the T-pose).
std::vector<double> sampleGaps(const SmplBody& body, const std::vector<BodyPrimitive>& primitives,
                               const Skeleton* skeleton, int side) {
  auto posed = [&](int joint, const Eigen::Vector3d& x) -> Eigen::Vector3d {
    return skeleton ? Eigen::Vector3d(skeleton->skinning[joint] * x) : x;
  };
  std::vector<double> gaps;
  for (const BodyPrimitive& arm : primitives) {
    if (!isArm(arm.region) || !below(body.model(), arm.joint, kShoulder[side])) continue;
    const Eigen::Vector3d a = posed(arm.joint, arm.a_m), b = posed(arm.joint, arm.b_m);
    for (int k = 0; k < kAxisSamples; ++k) {
      const double t = k / (kAxisSamples - 1.0);
      const Eigen::Vector3d p = a + t * (b - a);
      const double r = arm.ra_m + t * (arm.rb_m - arm.ra_m);
      double gap = std::numeric_limits<double>::infinity();
      for (const BodyPrimitive& trunk : primitives) {
        if (!isTrunk(trunk.region)) continue;
        gap = std::min(gap, roundConeDistance(p, posed(trunk.joint, trunk.a_m), posed(trunk.joint, trunk.b_m),
                                              trunk.ra_m, trunk.rb_m) - r);
      }
      gaps.push_back(gap);
    }
  }
  return gaps;
}

/// The smallest gap at `skeleton` over the samples that are clear of the trunk at rest by `clearance_m` (the arm's
/// root joins the trunk at the shoulder in every pose: no turn opens that).
double gapAt(const SmplBody& body, const std::vector<BodyPrimitive>& primitives, const Skeleton& skeleton, int side,
             const std::vector<double>& rest_gaps, double clearance_m) {
  const std::vector<double> gaps = sampleGaps(body, primitives, &skeleton, side);
  double gap = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < gaps.size(); ++k) {
    if (rest_gaps[k] >= clearance_m) gap = std::min(gap, gaps[k]);
  }
  return gap;
}

/// `pose` with shoulder `side` turned by `angle` about the world axis `axis` (through the joint).
SmplPose turnedShoulder(const SmplPose& pose, const Skeleton& skeleton, const BodyModel& model, int side,
                        const Eigen::Vector3d& axis, double angle) {
  SmplPose out = pose;
  const int j = kShoulder[side];
  const Eigen::Matrix3d parent = skeleton.world_T_joint[model.parents[j]].linear();
  const Eigen::Matrix3d local = axisAngleToMatrix(pose.pose_rad.segment<3>(3 * j));
  const Eigen::Matrix3d turn = axisAngleToMatrix(angle * axis);
  out.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(parent.transpose() * turn * parent * local);
  return out;
}
}  // namespace

double armTrunkGap(const SmplBody& body, const SmplPose& pose, int side, double clearance_m) {
  if (body.model().primitives.empty()) return std::numeric_limits<double>::infinity();
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  return gapAt(body, primitives, body.skeleton(pose), side, sampleGaps(body, primitives, nullptr, side), clearance_m);
}

SmplPose separateArms(const SmplBody& body, const SmplPose& pose, const ArmClearanceConfig& config,
                      std::array<double, 2>* opened_rad) {
  if (opened_rad) *opened_rad = {0.0, 0.0};
  if (body.model().primitives.empty() || !(config.clearance_m > 0)) return pose;
  const std::vector<BodyPrimitive> primitives = shapedPrimitives(body.model().primitives, body.betas());
  SmplPose out = pose;
  for (int side = 0; side < 2; ++side) {
    const Skeleton skeleton = body.skeleton(out);
    const std::vector<double> rest_gaps = sampleGaps(body, primitives, nullptr, side);
    auto gap = [&](const Skeleton& s) { return gapAt(body, primitives, s, side, rest_gaps, config.clearance_m); };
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
      return gap(body.skeleton(turnedShoulder(out, skeleton, body.model(), side, k, angle)));
    };
    double lo = 0.0, hi = config.max_angle_rad;
    if (gapOf(hi) < config.clearance_m) {
      lo = hi;
    } else {
      for (int s = 0; s < config.bisection_steps; ++s) {
        const double mid = 0.5 * (lo + hi);
        (gapOf(mid) >= config.clearance_m ? hi : lo) = mid;
      }
      lo = hi;
    }
    out = turnedShoulder(out, skeleton, body.model(), side, k, lo);
    if (opened_rad) (*opened_rad)[side] = lo;
  }
  return out;
}

}  // namespace gp
