#include "garment_prediction/core/motion/motion.h"

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/body/rotation.h"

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

int dropDiscontinuousStart(Motion& motion, double min_jump_rad_s) {
  // The motion starts after the last jump among its first kJumpWindow frames: with calibration frames in a row,
  // an earlier one does not stand out against the next jump, the last one does.
  const size_t n = motion.frames.size();
  size_t first = 0;
  for (size_t f = 0; f < static_cast<size_t>(kJumpWindow) && f + 2 < n; ++f) {
    const double jump = jointSpeedRadS(motion, f);
    if (!(jump > min_jump_rad_s)) continue;
    double after = 0.0;
    for (size_t g = f + 1; g < std::min(n - 1, f + 1 + kJumpWindow); ++g) after = std::max(after, jointSpeedRadS(motion, g));
    if (jump > kJumpRatio * after) first = f + 1;
  }
  motion.frames.erase(motion.frames.begin(), motion.frames.begin() + static_cast<long>(first));
  return static_cast<int>(first);
}

}  // namespace gp
