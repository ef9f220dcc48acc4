#include "garment_prediction/core/motion.h"

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/rotation.h"

namespace gp {

SmplPose interpolatePoses(const SmplPose& a, const SmplPose& b, double u) {
  SmplPose out;
  out.betas = (1.0 - u) * a.betas + u * b.betas;
  out.trans_m = (1.0 - u) * a.trans_m + u * b.trans_m;
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Quaterniond qa(axisAngleToMatrix(a.jointAxisAngle(j)));
    const Eigen::Quaterniond qb(axisAngleToMatrix(b.jointAxisAngle(j)));
    out.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(qa.slerp(u, qb).toRotationMatrix());
  }
  return out;
}

SmplPose Motion::sample(double t_s, bool loop) const {
  if (frames.empty()) return SmplPose();
  if (frames.size() == 1) return frames.front();
  const double duration = durationS();
  double t = loop ? std::fmod(t_s, duration) : std::clamp(t_s, 0.0, duration);
  if (t < 0.0) t += duration;
  const double x = t * fps;
  const size_t i = std::min(static_cast<size_t>(std::floor(x)), frames.size() - 2);
  const double u = std::clamp(x - static_cast<double>(i), 0.0, 1.0);
  if (u < 1e-9) return frames[i];
  if (u > 1.0 - 1e-9) return frames[i + 1];
  return interpolatePoses(frames[i], frames[i + 1], u);
}

SmplPose Motion::samplePingPong(double t_s) const {
  const double d = durationS();
  if (d <= 0) return sample(0.0, false);
  double t = std::fmod(std::abs(t_s), 2.0 * d);
  if (t > d) t = 2.0 * d - t;
  return sample(t, false);
}

double jointSpeedRadS(const Motion& motion, size_t frame) {
  if (frame + 1 >= motion.frames.size()) return 0.0;
  const SmplPose& a = motion.frames[frame];
  const SmplPose& b = motion.frames[frame + 1];
  double worst = 0.0;
  for (int j = 0; j < kNumJoints; ++j) {
    worst = std::max(worst, rotationAngleBetween(axisAngleToMatrix(a.jointAxisAngle(j)), axisAngleToMatrix(b.jointAxisAngle(j))));
  }
  return worst * motion.fps;
}

int dropDiscontinuousStart(Motion& motion, double max_joint_speed_rad_s) {
  int dropped = 0;
  while (motion.frames.size() > 2 && jointSpeedRadS(motion, 0) > max_joint_speed_rad_s) {
    motion.frames.erase(motion.frames.begin());
    ++dropped;
  }
  return dropped;
}

}  // namespace gp
