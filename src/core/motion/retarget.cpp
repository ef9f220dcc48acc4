#include "garment_prediction/core/motion/retarget.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/body/rotation.h"

namespace gp {

namespace {
/// The SMPL child that defines a joint's bone direction (-1 for leaves and the pelvis, whose rest frame is kept).
constexpr std::array<int, kNumJoints> kBoneChild = {-1, 4,  5,  6,  7,  8,  9,  10, 11, 12, -1, -1,
                                                     15, 16, 17, -1, 18, 19, 20, 21, 22, 23, -1, -1};

double degrees(double rad) { return rad * 180.0 / M_PI; }
}  // namespace

JointMap loadJointMap(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": cannot read joint map: " + e.what());
  }
  JointMap map;
  if (root["scale_m_per_unit"]) {
    const std::string s = root["scale_m_per_unit"].as<std::string>();
    if (s != "auto") {
      try {
        map.scale_m_per_unit = std::stod(s);
      } catch (const std::exception&) {
        throw FileError(path + ": scale_m_per_unit must be 'auto' or a positive number, got '" + s + "'");
      }
      if (!(map.scale_m_per_unit > 0)) throw FileError(path + ": scale_m_per_unit must be positive");
    }
  }
  const YAML::Node joints = root["joints"];
  if (!joints || !joints.IsMap()) throw FileError(path + ": missing map 'joints' (SMPL joint -> BVH joint)");
  for (const auto& kv : joints) {
    const std::string smpl = kv.first.as<std::string>();
    const int j = smplJointIndex(smpl);
    if (j < 0) throw FileError(path + ": '" + smpl + "' is not a SMPL joint name");
    map.bvh_joint[j] = kv.second.as<std::string>();
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (map.bvh_joint[j].empty()) throw FileError(path + ": SMPL joint '" + smplJointNames()[j] + "' is not mapped");
  }
  return map;
}

Motion retargetBvh(const BvhClip& clip, const JointMap& map, const SmplBody& body, RetargetReport* report) {
  std::array<int, kNumJoints> b;
  for (int j = 0; j < kNumJoints; ++j) {
    b[j] = clip.jointIndex(map.bvh_joint[j]);
    if (b[j] < 0) {
      throw InputError("joint map: BVH joint '" + map.bvh_joint[j] + "' (for SMPL '" + smplJointNames()[j] +
                       "') is not in the clip");
    }
  }
  const Joints& J = body.restJoints();
  const std::vector<Eigen::Vector3d> rest = bvhForwardKinematics(clip, -1);
  // The rotation that turns a bone is that of the BVH joint right above the child's joint; where the BVH has
  // extra joints at the same place (CMU: Spine1 -> Neck, LeftHand -> LeftFingerBase) it is not map(j)'s own.
  std::array<int, kNumJoints> rot_src = b;
  for (int j = 0; j < kNumJoints; ++j) {
    const int c = kBoneChild[j];
    if (c >= 0 && clip.parents[b[c]] >= 0) rot_src[j] = clip.parents[b[c]];
  }

  // Axes: BVH's y is up; the body's left is from the right hip to the left hip, made horizontal.
  const Eigen::Vector3d up(0, 1, 0);
  Eigen::Vector3d left = rest[b[1]] - rest[b[2]];
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9) throw InputError("BVH rest skeleton: the hips coincide, cannot find the body's left");
  left.normalize();
  Eigen::Matrix3d C;  // SMPL <- BVH
  C.row(0) = left.transpose();
  C.row(1) = up.transpose();
  C.row(2) = left.cross(up).transpose();

  // Scale: leg length (hip -> knee -> ankle) ratio unless given, over the leg bones the BVH has (a map that puts
  // hip and knee on one BVH joint leaves that bone out on both sides instead of halving the BVH's leg).
  double scale = map.scale_m_per_unit;
  if (!(scale > 0)) {
    double extent = 0.0;
    for (const Eigen::Vector3d& p : rest) extent = std::max(extent, (p - rest[b[0]]).norm());
    double smpl_leg = 0.0, bvh_leg = 0.0;
    for (const auto& [from, to] : {std::pair<int, int>{1, 4}, {4, 7}, {2, 5}, {5, 8}}) {
      const double bvh_bone = (rest[b[from]] - rest[b[to]]).norm();
      if (!(bvh_bone > 1e-6 * extent)) continue;
      bvh_leg += bvh_bone;
      smpl_leg += (J.row(from) - J.row(to)).norm();
    }
    if (!(bvh_leg > 0.0) || !(smpl_leg > 0.0)) {
      throw InputError("joint map: the hips, knees and ankles map to BVH joints at one place, so the clip's scale "
                       "cannot be found from its legs; give scale_m_per_unit");
    }
    scale = smpl_leg / bvh_leg;
  }

  // Rest alignment A_j: SMPL T-pose bone -> BVH rest bone (in SMPL axes).
  std::array<Eigen::Matrix3d, kNumJoints> A;
  double max_align = 0.0;
  for (int j = 0; j < kNumJoints; ++j) {
    A[j].setIdentity();
    const int c = kBoneChild[j];
    if (c < 0) continue;
    const Eigen::Vector3d d_smpl = (J.row(c) - J.row(j)).transpose();
    const Eigen::Vector3d d_bvh = C * (rest[b[c]] - rest[b[j]]);
    if (d_smpl.norm() < 1e-9 || d_bvh.norm() < 1e-9) continue;
    A[j] = rotationBetween(d_smpl, d_bvh);
    max_align = std::max(max_align, rotationAngleBetween(A[j], Eigen::Matrix3d::Identity()));
  }

  Motion motion;
  motion.fps = clip.fps;
  motion.frames.resize(clip.numFrames());
  double dir_sum = 0.0, dir_max = 0.0, pos_sum = 0.0, pos_max = 0.0;
  long dir_n = 0, pos_n = 0;
  std::vector<Eigen::Quaterniond> global;
  for (int f = 0; f < clip.numFrames(); ++f) {
    const std::vector<Eigen::Vector3d> pos = bvhForwardKinematics(clip, f, &global);
    std::array<Eigen::Matrix3d, kNumJoints> R;
    SmplPose& p = motion.frames[f];
    p.betas = body.betas();
    for (int j = 0; j < kNumJoints; ++j) {
      R[j] = C * global[rot_src[j]].toRotationMatrix() * C.transpose() * A[j];
      const int parent = kSmplParents[j];
      const Eigen::Matrix3d local = parent < 0 ? R[j] : Eigen::Matrix3d(R[parent].transpose() * R[j]);
      p.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(local);
    }
    const Eigen::Vector3d root = scale * (C * pos[b[0]]);
    p.trans_m = root - J.row(0).transpose();

    if (report) {
      const Skeleton s = body.skeleton(p);
      for (int j = 0; j < kNumJoints; ++j) {
        const Eigen::Vector3d bvh_pos = scale * (C * pos[b[j]]);
        const double e = (s.jointPosition(j) - bvh_pos).norm();
        pos_sum += e;
        pos_max = std::max(pos_max, e);
        ++pos_n;
        const int c = kBoneChild[j];
        if (c < 0) continue;
        const Eigen::Vector3d ds = s.jointPosition(c) - s.jointPosition(j);
        const Eigen::Vector3d db = C * (pos[b[c]] - pos[b[j]]);
        const double cosang = std::clamp(ds.normalized().dot(db.normalized()), -1.0, 1.0);
        const double a = degrees(std::acos(cosang));
        dir_sum += a;
        dir_max = std::max(dir_max, a);
        ++dir_n;
      }
    }
  }
  if (report) {
    report->scale_m_per_unit = scale;
    report->max_rest_alignment_deg = degrees(max_align);
    report->mean_bone_direction_error_deg = dir_n ? dir_sum / dir_n : 0.0;
    report->max_bone_direction_error_deg = dir_max;
    report->mean_joint_position_error_m = pos_n ? pos_sum / pos_n : 0.0;
    report->max_joint_position_error_m = pos_max;
  }
  return motion;
}

}  // namespace gp
