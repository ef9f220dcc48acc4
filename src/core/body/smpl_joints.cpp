#include "garment_prediction/core/body/smpl_joints.h"

namespace gp {

const std::array<std::string, kNumJoints>& smplJointNames() {
  static const std::array<std::string, kNumJoints> kNames = {
      "pelvis",        "left_hip",       "right_hip",      "spine1",     "left_knee",   "right_knee",
      "spine2",        "left_ankle",     "right_ankle",    "spine3",     "left_foot",   "right_foot",
      "neck",          "left_collar",    "right_collar",   "head",       "left_shoulder", "right_shoulder",
      "left_elbow",    "right_elbow",    "left_wrist",     "right_wrist", "left_hand",   "right_hand"};
  return kNames;
}

int smplJointIndex(const std::string& name) {
  const auto& names = smplJointNames();
  for (int j = 0; j < kNumJoints; ++j) {
    if (names[j] == name) return j;
  }
  return -1;
}

}  // namespace gp
