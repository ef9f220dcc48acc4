#pragma once
// Round cones (capsules with linearly varying radius) that make up the procedural mannequin, and the
// analytic signed distance of their smooth union.

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/body/smpl_joints.h"

namespace gp {

/// What part of the body a primitive models (garment generators select by region).
enum class BodyRegion : int { kTorso = 0, kHips, kNeck, kHead, kUpperArm, kForearm, kHand, kThigh, kShin, kFoot };

/// A round cone from a_m (radius ra_m) to b_m (radius rb_m), rigidly attached to `joint`.
/// Positions in the rest pose, SMPL frame [m]. shape_dirs: d(a, b, ra, rb) / d(beta), 8 x 10.
struct BodyPrimitive {
  int joint = 0;
  BodyRegion region = BodyRegion::kTorso;
  Eigen::Vector3d a_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d b_m = Eigen::Vector3d::Zero();
  double ra_m = 0.0;
  double rb_m = 0.0;
  Eigen::Matrix<double, 8, kNumBetas> shape_dirs = Eigen::Matrix<double, 8, kNumBetas>::Zero();
};

/// Signed distance [m] of point p to one round cone (negative inside). Exact for ra == rb (a capsule);
/// for ra != rb the radius is interpolated at the closest axis point, a close bound for gentle tapers.
double roundConeDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                         double rb);

/// Polynomial smooth minimum (Quilez) with blend radius k [m]; k = 0 is min().
double smoothMin(double d1, double d2, double k);

/// Signed distance [m] of the smooth union of `primitives` (all used if `select` is empty, else those with
/// select[i]) inflated by `inflate_m`. Rest pose. Negative inside.
double unionDistance(const std::vector<BodyPrimitive>& primitives, const Eigen::Vector3d& p, double blend_m,
                     double inflate_m = 0.0);

/// Primitives with shape coefficients applied (linear in betas, like SMPL's shape blend shapes).
std::vector<BodyPrimitive> shapedPrimitives(const std::vector<BodyPrimitive>& primitives,
                                            const Eigen::Matrix<double, kNumBetas, 1>& betas);

}  // namespace gp
