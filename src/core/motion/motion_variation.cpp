#include "garment_prediction/core/motion/motion_variation.h"

#include <cmath>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

const std::array<int, kNumJoints>& smplMirrorJoints() {
  static const std::array<int, kNumJoints> twins = [] {
    std::array<int, kNumJoints> t{};
    const auto& names = smplJointNames();
    for (int j = 0; j < kNumJoints; ++j) {
      std::string twin = names[j];
      if (twin.rfind("left_", 0) == 0) twin = "right_" + twin.substr(5);
      else if (twin.rfind("right_", 0) == 0) twin = "left_" + twin.substr(6);
      t[j] = smplJointIndex(twin);
    }
    return t;
  }();
  return twins;
}

SmplPose mirroredPose(const SmplPose& pose) {
  SmplPose out = pose;
  const auto& twins = smplMirrorJoints();
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d a = pose.jointAxisAngle(twins[j]);
    out.pose_rad.segment<3>(3 * j) = Eigen::Vector3d(a.x(), -a.y(), -a.z());
  }
  out.trans_m.x() = -pose.trans_m.x();
  return out;
}

Motion mirrored(const Motion& motion) {
  Motion out = motion;
  for (SmplPose& p : out.frames) p = mirroredPose(p);
  out.name += "|mirrored";
  return out;
}

Motion retimed(const Motion& motion, double speed) {
  if (!std::isfinite(speed) || speed < kMinMotionSpeed || speed > kMaxMotionSpeed) {
    throw InputError("motion speed " + std::to_string(speed) + " (expected " + std::to_string(kMinMotionSpeed) +
                     " to " + std::to_string(kMaxMotionSpeed) + ")");
  }
  if (speed == 1.0 || motion.frames.size() < 2) return motion;
  Motion out;
  out.name = motion.name + "|x" + std::to_string(speed);
  out.fps = motion.fps;
  const double duration_s = motion.durationS();
  const long frames = static_cast<long>(std::floor(duration_s / speed * motion.fps + 1e-9)) + 1;
  out.frames.reserve(static_cast<size_t>(frames));
  for (long k = 0; k < frames; ++k) out.frames.push_back(motion.sample(k * speed / motion.fps, false));
  return out;
}

}  // namespace gp
