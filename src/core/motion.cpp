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

}  // namespace gp
