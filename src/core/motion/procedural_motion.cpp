#include "garment_prediction/core/motion/procedural_motion.h"

#include <cmath>
#include <random>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/body/rotation.h"

namespace gp {

namespace {
using Vec3 = Eigen::Vector3d;

Eigen::Matrix3d rx(double a) { return Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix(); }
Eigen::Matrix3d ry(double a) { return Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix(); }
Eigen::Matrix3d rz(double a) { return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix(); }

/// Intrinsic x-y-z Euler angles to a rotation: R = Rx * Ry * Rz.
Eigen::Matrix3d euler(const Vec3& e) { return rx(e.x()) * ry(e.y()) * rz(e.z()); }

void setJoint(SmplPose& p, int j, const Eigen::Matrix3d& R) { p.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(R); }

bool isRight(int j) { return smplJointNames()[j].rfind("right_", 0) == 0; }

// Rotation axes in SMPL's rest frames: x left, y up, z forward. A hanging limb swings forward under a negative
// rotation about x; the left arm (along +x) lowers under a negative rotation about z. Right-side joints mirror
// the left ones by negating the y and z angles.
constexpr double kArmDown = 1.25;  // shoulder rotation that brings a T-pose arm down to the side [rad]
}  // namespace

ProceduralKind parseProceduralKind(const std::string& name) {
  if (name == "walk") return ProceduralKind::kWalk;
  if (name == "arm_raise") return ProceduralKind::kArmRaise;
  if (name == "random") return ProceduralKind::kRandom;
  throw InputError("unknown procedural motion '" + name + "' (expected walk, arm_raise or random)");
}

void smplJointLimits(int joint, Vec3& lower, Vec3& upper) {
  // Left-side (and midline) limits as intrinsic x-y-z Euler angles [rad].
  static const std::array<std::array<double, 6>, kNumJoints> kLimits = {{
      {-0.2, -0.5, -0.1, 0.2, 0.5, 0.1},      // pelvis
      {-1.2, -0.4, -0.2, 0.4, 0.4, 0.6},      // left_hip
      {-1.2, -0.4, -0.2, 0.4, 0.4, 0.6},      // right_hip (mirrored below)
      {-0.3, -0.3, -0.25, 0.4, 0.3, 0.25},    // spine1
      {0.0, -0.1, -0.05, 1.8, 0.1, 0.05},     // left_knee
      {0.0, -0.1, -0.05, 1.8, 0.1, 0.05},     // right_knee
      {-0.2, -0.3, -0.2, 0.3, 0.3, 0.2},      // spine2
      {-0.4, -0.2, -0.2, 0.4, 0.2, 0.2},      // left_ankle
      {-0.4, -0.2, -0.2, 0.4, 0.2, 0.2},      // right_ankle
      {-0.2, -0.3, -0.2, 0.3, 0.3, 0.2},      // spine3
      {-0.3, 0.0, 0.0, 0.3, 0.0, 0.0},        // left_foot
      {-0.3, 0.0, 0.0, 0.3, 0.0, 0.0},        // right_foot
      {-0.4, -0.5, -0.3, 0.4, 0.5, 0.3},      // neck
      {-0.1, -0.2, -0.2, 0.1, 0.2, 0.3},      // left_collar
      {-0.1, -0.2, -0.2, 0.1, 0.2, 0.3},      // right_collar
      {-0.3, -0.4, -0.2, 0.3, 0.4, 0.2},      // head
      {-1.0, -1.0, -1.3, 1.0, 0.6, 0.9},      // left_shoulder
      {-1.0, -1.0, -1.3, 1.0, 0.6, 0.9},      // right_shoulder
      {-0.5, -2.2, -0.05, 0.5, 0.0, 0.05},    // left_elbow
      {-0.5, -2.2, -0.05, 0.5, 0.0, 0.05},    // right_elbow
      {-0.5, -0.5, -0.5, 0.5, 0.5, 0.5},      // left_wrist
      {-0.5, -0.5, -0.5, 0.5, 0.5, 0.5},      // right_wrist
      {-0.2, -0.2, -0.2, 0.2, 0.2, 0.2},      // left_hand
      {-0.2, -0.2, -0.2, 0.2, 0.2, 0.2},      // right_hand
  }};
  const auto& l = kLimits[joint];
  lower = Vec3(l[0], l[1], l[2]);
  upper = Vec3(l[3], l[4], l[5]);
  if (isRight(joint)) {
    // Mirror across the sagittal plane: y and z angles change sign (and so swap bounds).
    const Vec3 lo = lower, hi = upper;
    lower = Vec3(lo.x(), -hi.y(), -hi.z());
    upper = Vec3(hi.x(), -lo.y(), -lo.z());
  }
}

Motion makeProceduralMotion(const ProceduralConfig& c) {
  if (!(c.fps > 0) || !(c.duration_s > 0) || !(c.cycle_s > 0)) {
    throw InputError("procedural motion: fps, duration_s and cycle_s must be positive");
  }
  if (!(c.intensity >= 0 && c.intensity <= 1.5)) throw InputError("procedural motion: intensity must be in [0, 1.5]");
  Motion m;
  m.fps = c.fps;
  const int n = static_cast<int>(std::floor(c.duration_s * c.fps)) + 1;
  m.frames.resize(n);
  const double k = c.intensity;

  // Random motion: per joint and axis, three sines of random frequency and phase, mapped into the limits.
  struct Wave {
    double hz, phase;
  };
  std::vector<std::array<std::array<Wave, 3>, 3>> waves(kNumJoints);
  if (c.kind == ProceduralKind::kRandom) {
    std::mt19937 rng(c.seed);
    std::uniform_real_distribution<double> hz(0.05, std::max(0.06, c.random_max_hz));
    std::uniform_real_distribution<double> phase(0.0, 2.0 * M_PI);
    for (auto& joint : waves) {
      for (auto& axis : joint) {
        for (Wave& w : axis) w = {hz(rng), phase(rng)};
      }
    }
  }

  for (int f = 0; f < n; ++f) {
    const double t = f / c.fps;
    const double phi = 2.0 * M_PI * t / c.cycle_s;
    SmplPose& p = m.frames[f];
    p.trans_m = Vec3(0.0, c.pelvis_height_m, 0.0);
    switch (c.kind) {
      case ProceduralKind::kWalk: {
        const double s = std::sin(phi);
        setJoint(p, 1, rx(-0.45 * k * s));
        setJoint(p, 2, rx(0.45 * k * s));
        setJoint(p, 4, rx(k * (0.1 + 0.55 * std::max(0.0, std::sin(phi + 0.9)))));
        setJoint(p, 5, rx(k * (0.1 + 0.55 * std::max(0.0, std::sin(phi + 0.9 + M_PI)))));
        setJoint(p, 7, rx(0.15 * k * std::sin(phi - 0.5)));
        setJoint(p, 8, rx(-0.15 * k * std::sin(phi - 0.5)));
        setJoint(p, 16, rx(0.35 * k * s) * rz(-kArmDown));
        setJoint(p, 17, rx(-0.35 * k * s) * rz(kArmDown));
        setJoint(p, 18, ry(-0.3 * k));
        setJoint(p, 19, ry(0.3 * k));
        setJoint(p, 6, ry(0.08 * k * s));
        setJoint(p, 0, ry(-0.05 * k * s));
        p.trans_m.y() += 0.015 * k * std::cos(2.0 * phi);
        break;
      }
      case ProceduralKind::kArmRaise: {
        const double a = -0.1 - 1.15 * k * std::cos(phi);
        setJoint(p, 16, rz(a));
        setJoint(p, 17, rz(-a));
        setJoint(p, 18, ry(-0.2 * k * (1.0 - std::cos(phi))));
        setJoint(p, 19, ry(0.2 * k * (1.0 - std::cos(phi))));
        break;
      }
      case ProceduralKind::kRandom: {
        for (int j = 0; j < kNumJoints; ++j) {
          Vec3 lo, hi;
          smplJointLimits(j, lo, hi);
          Vec3 e;
          for (int a = 0; a < 3; ++a) {
            double v = 0.0;
            for (const Wave& w : waves[j][a]) v += std::sin(2.0 * M_PI * w.hz * t + w.phase);
            e[a] = 0.5 * (lo[a] + hi[a]) + 0.5 * (hi[a] - lo[a]) * std::min(1.0, k) * v / 3.0;
          }
          // Arms hang: the random arm motion is centred on arms down rather than the T-pose.
          if (j == 16 || j == 17) e.z() += (j == 16 ? -0.5 : 0.5) * std::min(1.0, k);
          setJoint(p, j, euler(e));
        }
        break;
      }
    }
  }
  const char* names[] = {"walk", "arm_raise", "random"};
  m.name = std::string("procedural:") + names[static_cast<int>(c.kind)];
  return m;
}

}  // namespace gp
