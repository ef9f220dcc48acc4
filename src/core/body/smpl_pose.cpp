#include "garment_prediction/core/body/smpl_pose.h"

#include <cmath>
#include <sstream>

#include "garment_prediction/core/util/error.h"

namespace gp {

std::string checkPose(const SmplPose& pose, const PoseLimits& limits) {
  // The message is only built for a bad pose: a valid one (every pose of a stream) costs no allocation.
  const auto why = [](const auto&... parts) {
    std::ostringstream s;
    (s << ... << parts);
    return s.str();
  };
  for (int k = 0; k < kNumBetas; ++k) {
    if (!std::isfinite(pose.betas[k])) {
      return why("betas[", k, "] is not finite");
    }
    if (std::abs(pose.betas[k]) > limits.max_abs_beta) {
      return why("betas[", k, "] = ", pose.betas[k], " is outside +-", limits.max_abs_beta);
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d aa = pose.jointAxisAngle(j);
    if (!aa.allFinite()) {
      return why("pose of joint ", j, " (", smplJointNames()[j], ") is not finite");
    }
    if (aa.norm() > limits.max_joint_angle_rad) {
      return why("pose of joint ", j, " (", smplJointNames()[j], ") has angle ", aa.norm(), " rad, above ", limits.max_joint_angle_rad);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(pose.trans_m[a])) {
      return why("trans[", a, "] is not finite");
    }
    if (std::abs(pose.trans_m[a]) > limits.max_abs_trans_m) {
      return why("trans[", a, "] = ", pose.trans_m[a], " m is outside +-", limits.max_abs_trans_m, " m");
    }
  }
  return {};
}

SmplPose makePose(const std::vector<double>& betas, const std::vector<double>& pose_rad,
                  const std::vector<double>& trans_m) {
  auto require = [](const std::vector<double>& v, size_t n, const char* name) {
    if (v.size() != n) {
      throw InputError(std::string(name) + " has " + std::to_string(v.size()) + " values, expected " +
                       std::to_string(n));
    }
  };
  require(betas, kNumBetas, "betas");
  require(pose_rad, kPoseDim, "pose");
  require(trans_m, 3, "trans");
  SmplPose p;
  p.betas = Eigen::Map<const Betas>(betas.data());
  p.pose_rad = Eigen::Map<const Eigen::Matrix<double, kPoseDim, 1>>(pose_rad.data());
  p.trans_m = Eigen::Map<const Eigen::Vector3d>(trans_m.data());
  return p;
}

}  // namespace gp
