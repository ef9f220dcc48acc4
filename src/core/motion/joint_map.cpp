#include "garment_prediction/core/motion/joint_map.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/yaml_file.h"

namespace gp {

Eigen::Vector3d parseAxis(const std::string& text) {
  const bool negative = !text.empty() && text[0] == '-';
  const std::string axis = negative ? text.substr(1) : text;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (axis == "x") v.x() = 1;
  else if (axis == "y") v.y() = 1;
  else if (axis == "z") v.z() = 1;
  else throw InputError("axis must be x, y or z with an optional '-', got '" + text + "'");
  return negative ? Eigen::Vector3d(-v) : v;
}

void validateJointMap(const JointMap& map) {
  const auto& names = smplJointNames();
  for (const int j : {0, 1, 2}) {
    if (!map.mapped(j)) {
      throw InputError("SMPL joint '" + names[j] + "' must be mapped (the pelvis and both hips give the root and "
                       "the skeleton's left-right axis)");
    }
  }
  if (!(map.scale_m_per_unit >= 0.0) || !std::isfinite(map.scale_m_per_unit)) {
    throw InputError("scale_m_per_unit must be 'auto' or a positive number");
  }
  if (!map.up.allFinite() || std::abs(map.up.norm() - 1.0) > 1e-9) throw InputError("up_axis must be a unit axis");
  for (int j = 0; j < kNumJoints; ++j) {
    const Eigen::Vector3d& c = map.rest_correction_rad[j];
    if (!c.allFinite() || c.norm() > M_PI + 1e-9) {
      throw InputError("rest_correction_deg of '" + names[j] + "' must be finite and at most 180 degrees");
    }
    if (!map.mapped(j)) {
      if (!c.isZero()) throw InputError("rest_correction_deg of '" + names[j] + "': the joint is left out");
      continue;
    }
    // Sharing: the previous joint of the same skeleton joint must be this one's SMPL parent, and this one that
    // parent's bone child (a chain along the bones, which is what the split is defined on).
    const int p = kSmplParents[j];
    for (int i = 0; i < j; ++i) {
      if (map.skeleton_joint[i] != map.skeleton_joint[j]) continue;
      bool later_share = false;  // i is the last sharer before j only if no k in (i, j) shares too
      for (int k = i + 1; k < j; ++k) later_share = later_share || map.skeleton_joint[k] == map.skeleton_joint[j];
      if (later_share) continue;
      if (i != p || kSmplBoneChild[p] != j) {
        throw InputError("SMPL joints '" + names[i] + "' and '" + names[j] + "' share skeleton joint '" +
                         map.skeleton_joint[j] + "' but are not a chain along SMPL's bones (e.g. spine2 -> spine3)");
      }
      if (!map.rest_correction_rad[i].isZero()) {
        throw InputError("rest_correction_deg of '" + names[i] + "': only the top joint of a shared chain ('" +
                         names[j] + "' or above) has a rotation of its own");
      }
    }
  }
}

JointMap loadJointMap(const std::string& path) {
  const YAML::Node root = loadYamlFile(path, "joint map");
  JointMap map;
  try {
    if (!root.IsMap()) throw FileError(path + ": a joint map is a YAML map with 'joints'");
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key != "scale_m_per_unit" && key != "up_axis" && key != "joints" && key != "rest_correction_deg") {
        throw FileError(path + ": unknown key '" + key +
                        "' (expected scale_m_per_unit, up_axis, joints, rest_correction_deg)");
      }
    }
    if (root["scale_m_per_unit"]) {
      const std::string s = root["scale_m_per_unit"].as<std::string>();
      if (s != "auto") {
        try {
          map.scale_m_per_unit = std::stod(s);
        } catch (const std::exception&) {
          throw FileError(path + ": scale_m_per_unit must be 'auto' or a positive number, got '" + s + "'");
        }
        if (!(map.scale_m_per_unit > 0) || !std::isfinite(map.scale_m_per_unit)) {
          throw FileError(path + ": scale_m_per_unit must be positive and finite, got '" + s + "'");
        }
      }
    }
    if (root["up_axis"]) map.up = parseAxis(root["up_axis"].as<std::string>());
    const YAML::Node joints = root["joints"];
    if (!joints || !joints.IsMap()) throw FileError(path + ": missing map 'joints' (SMPL joint -> skeleton joint)");
    for (const auto& kv : joints) {
      const std::string smpl = kv.first.as<std::string>();
      const int j = smplJointIndex(smpl);
      if (j < 0) throw FileError(path + ": '" + smpl + "' is not a SMPL joint name");
      if (kv.second.IsNull()) continue;  // left out
      if (!kv.second.IsScalar()) throw FileError(path + ": joints." + smpl + " must be a joint name or ~");
      map.skeleton_joint[j] = kv.second.as<std::string>();
      if (map.skeleton_joint[j].empty()) throw FileError(path + ": joints." + smpl + " is an empty name");
    }
    if (const YAML::Node corr = root["rest_correction_deg"]) {
      if (!corr.IsMap()) throw FileError(path + ": rest_correction_deg must map SMPL joints to [x, y, z] degrees");
      for (const auto& kv : corr) {
        const std::string smpl = kv.first.as<std::string>();
        const int j = smplJointIndex(smpl);
        if (j < 0) throw FileError(path + ": rest_correction_deg: '" + smpl + "' is not a SMPL joint name");
        if (!kv.second.IsSequence() || kv.second.size() != 3) {
          throw FileError(path + ": rest_correction_deg." + smpl + " must be [x, y, z] in degrees");
        }
        for (int k = 0; k < 3; ++k) map.rest_correction_rad[j][k] = kv.second[k].as<double>() * M_PI / 180.0;
      }
    }
    // Leaving a joint out is said explicitly ("left_hand: ~"): a joint missing from the file is a typo or a cut file.
    for (int j = 0; j < kNumJoints; ++j) {
      if (!joints[smplJointNames()[j]]) {
        throw FileError(path + ": SMPL joint '" + smplJointNames()[j] + "' is not mapped (name its skeleton joint, or "
                        "write '" + smplJointNames()[j] + ": ~' to leave it out)");
      }
    }
    validateJointMap(map);
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": malformed joint map: " + e.what());
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  return map;
}

}  // namespace gp
