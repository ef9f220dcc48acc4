#include "garment_prediction/core/motion/retarget.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
double degrees(double rad) { return rad * 180.0 / M_PI; }

bool isBelow(const RestSkeleton& s, int joint, int ancestor) {
  for (int k = s.parents[joint]; k >= 0; k = s.parents[k]) {
    if (k == ancestor) return true;
  }
  return false;
}
}  // namespace

RestSkeleton bvhRestSkeleton(const BvhClip& clip) {
  RestSkeleton s;
  s.names = clip.names;
  s.parents = clip.parents;
  s.positions = bvhForwardKinematics(clip, -1);
  return s;
}

Retargeter::Retargeter(const RestSkeleton& rest, const JointMap& map, const SmplBody& body) : body_(body) {
  validateJointMap(map);
  const auto& smpl_names = smplJointNames();
  const auto& b = driver_;
  for (int j = 0; j < kNumJoints; ++j) {
    driver_[j] = -1;
    if (!map.mapped(j)) continue;
    for (size_t k = 0; k < rest.names.size(); ++k) {
      if (rest.names[k] == map.skeleton_joint[j]) driver_[j] = static_cast<int>(k);
    }
    if (b[j] < 0) {
      throw InputError("joint map: skeleton joint '" + map.skeleton_joint[j] + "' (for SMPL '" + smpl_names[j] +
                       "') is not in the skeleton");
    }
  }
  const Joints& J = body.restJoints();
  const std::vector<Eigen::Vector3d>& P = rest.positions;

  // Bone ends run through left-out joints, which move rigidly with their parent.
  for (int j = 0; j < kNumJoints; ++j) {
    int e = kSmplBoneChild[j];
    while (e >= 0 && b[e] < 0) e = kSmplBoneChild[e];
    bone_end_[j] = b[j] < 0 ? -1 : e;
  }
  // Shared chains (validateJointMap made them chains along the bones): bottom..top in index order.
  for (int j = 0; j < kNumJoints; ++j) {
    if (b[j] < 0) {
      kind_[j] = Kind::kLeftOut;
      continue;
    }
    kind_[j] = Kind::kDriven;
    int top = j;
    while (kSmplBoneChild[top] >= 0 && b[kSmplBoneChild[top]] == b[j]) top = kSmplBoneChild[top];
    if (top == j) continue;
    int bottom = j, n = 1;
    while (kSmplParents[bottom] >= 0 && b[kSmplParents[bottom]] == b[j]) bottom = kSmplParents[bottom];
    int k = 1;
    for (int m = bottom; m != j; m = kSmplBoneChild[m]) ++k;
    for (int m = bottom; m != top; m = kSmplBoneChild[m]) ++n;
    kind_[j] = Kind::kShared;
    chain_base_[j] = kSmplParents[bottom];
    chain_top_[j] = top;
    chain_fraction_[j] = static_cast<double>(k) / n;
    if (chain_base_[j] < 0) {
      throw InputError("joint map: the pelvis cannot share a skeleton joint ('" + map.skeleton_joint[j] + "')");
    }
  }

  // Axes: the map's up; the body's left is from the right hip to the left hip, made horizontal.
  const Eigen::Vector3d up = map.up;
  Eigen::Vector3d left = P[b[1]] - P[b[2]];
  left -= left.dot(up) * up;
  if (left.norm() < 1e-9) {
    throw InputError("rest skeleton: the hips coincide (seen along up_axis), cannot find the body's left");
  }
  left.normalize();
  C_.row(0) = left.transpose();
  C_.row(1) = up.transpose();
  C_.row(2) = left.cross(up).transpose();

  // Scale: leg length (hip -> knee -> ankle) ratio unless given, over the leg bones both skeletons have (a map that
  // puts hip and knee on one joint leaves that bone out on both sides instead of halving the skeleton's leg).
  scale_ = map.scale_m_per_unit;
  if (!(scale_ > 0)) {
    double extent = 0.0;
    for (const Eigen::Vector3d& p : P) extent = std::max(extent, (p - P[b[0]]).norm());
    double smpl_leg = 0.0, skel_leg = 0.0;
    for (const auto& [from, to] : {std::pair<int, int>{1, 4}, {4, 7}, {2, 5}, {5, 8}}) {
      if (b[from] < 0 || b[to] < 0) continue;
      const double bone = (P[b[from]] - P[b[to]]).norm();
      if (!(bone > 1e-6 * extent)) continue;
      skel_leg += bone;
      smpl_leg += (J.row(from) - J.row(to)).norm();
    }
    if (!(skel_leg > 0.0) || !(smpl_leg > 0.0)) {
      throw InputError("joint map: the hips, knees and ankles map to skeleton joints at one place (or are left "
                       "out), so the scale cannot be found from the legs; give scale_m_per_unit");
    }
    scale_ = smpl_leg / skel_leg;
  }

  // Rotation sources and rest alignments of the driven joints.
  const auto align = [&](const Eigen::Vector3d& d_smpl, const Eigen::Vector3d& d_skeleton, Eigen::Matrix3d& A) {
    const Eigen::Vector3d d = C_ * d_skeleton;
    if (d_smpl.norm() > 1e-9 && d.norm() > 1e-9) A = rotationBetween(d_smpl, d);
  };
  for (int j = 0; j < kNumJoints; ++j) {
    A_[j].setIdentity();
    src_[j] = b[j];
    if (kind_[j] != Kind::kDriven) continue;
    const int e = bone_end_[j];
    if (e >= 0) {
      if (!isBelow(rest, b[e], b[j])) {
        throw InputError("joint map: skeleton joint '" + map.skeleton_joint[e] + "' (SMPL '" + smpl_names[e] +
                         "') is not below '" + map.skeleton_joint[j] + "' (SMPL '" + smpl_names[j] + "')");
      }
      // The rotation that turns the bone is that of the skeleton joint right above the bone end's; where the
      // skeleton has extra joints at one place (CMU: Spine1 -> Neck, LeftHand -> LeftFingerBase) not map(j)'s own.
      src_[j] = rest.parents[b[e]];
      align(J.row(e) - J.row(j), P[b[e]] - P[b[j]], A_[j]);
    } else if (kSmplBoneChild[j] >= 0) {
      // The SMPL bone's end is left out; a skeleton joint with a single child (a BVH end site) still shows which
      // way the bone points at rest.
      int only_child = -1, children = 0;
      for (size_t k = 0; k < rest.parents.size(); ++k) {
        if (rest.parents[k] == b[j]) only_child = static_cast<int>(k), ++children;
      }
      if (children == 1) align(J.row(kSmplBoneChild[j]) - J.row(j), P[only_child] - P[b[j]], A_[j]);
    }
    max_align_rad_ = std::max(max_align_rad_, rotationAngleBetween(A_[j], Eigen::Matrix3d::Identity()));
    A_[j] = A_[j] * axisAngleToMatrix(map.rest_correction_rad[j]);
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (kind_[j] == Kind::kDriven && std::find(required_.begin(), required_.end(), src_[j]) == required_.end()) {
      required_.push_back(src_[j]);
    }
  }
}

void Retargeter::retarget(const std::vector<Eigen::Quaterniond>& world_rotations, const Eigen::Vector3d& root_position,
                          SmplPose& pose) const {
  std::array<Eigen::Matrix3d, kNumJoints> R;
  for (int j = 0; j < kNumJoints; ++j) {
    if (kind_[j] == Kind::kDriven) R[j] = C_ * world_rotations[src_[j]].toRotationMatrix() * C_.transpose() * A_[j];
  }
  // Parents precede children, and a chain's top follows its base: one pass fills the rest.
  for (int j = 0; j < kNumJoints; ++j) {
    if (kind_[j] == Kind::kLeftOut) {
      R[j] = R[kSmplParents[j]];
    } else if (kind_[j] == Kind::kShared) {
      const Eigen::Matrix3d& base = R[chain_base_[j]];
      const Eigen::Quaterniond q(Eigen::Matrix3d(base.transpose() * R[chain_top_[j]]));
      R[j] = base * Eigen::Quaterniond::Identity().slerp(chain_fraction_[j], q).toRotationMatrix();
    }
  }
  pose.betas = body_.betas();
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent = kSmplParents[j];
    const Eigen::Matrix3d local = parent < 0 ? R[j] : Eigen::Matrix3d(R[parent].transpose() * R[j]);
    pose.pose_rad.segment<3>(3 * j) = matrixToAxisAngle(local);
  }
  pose.trans_m = toSmplPosition_m(root_position) - body_.restJoints().row(0).transpose();
}

void Retargeter::describe(RetargetReport& report) const {
  report.scale_m_per_unit = scale_;
  report.max_rest_alignment_deg = degrees(max_align_rad_);
  report.bones.clear();
  report.left_out.clear();
  report.shared.clear();
  for (int j = 0; j < kNumJoints; ++j) {
    if (kind_[j] == Kind::kLeftOut) report.left_out.push_back(j);
    if (kind_[j] == Kind::kShared) report.shared.push_back(j);
    if (kind_[j] == Kind::kDriven && bone_end_[j] >= 0) report.bones.emplace_back(j, bone_end_[j]);
  }
}

Motion retargetBvh(const BvhClip& clip, const JointMap& map, const SmplBody& body, RetargetReport* report) {
  const Retargeter retargeter(bvhRestSkeleton(clip), map, body);
  Motion motion;
  motion.fps = clip.fps;
  motion.frames.resize(clip.numFrames());
  RetargetReport r;
  retargeter.describe(r);
  double dir_sum = 0.0, pos_sum = 0.0;
  long dir_n = 0, pos_n = 0;
  std::vector<Eigen::Quaterniond> global;
  for (int f = 0; f < clip.numFrames(); ++f) {
    const std::vector<Eigen::Vector3d> pos = bvhForwardKinematics(clip, f, &global);
    SmplPose& p = motion.frames[f];
    retargeter.retarget(global, pos[retargeter.rootJoint()], p);
    if (!report) continue;
    const Skeleton s = body.skeleton(p);
    for (int j = 0; j < kNumJoints; ++j) {
      if (retargeter.driver(j) < 0) continue;
      const double e = (s.jointPosition(j) - retargeter.toSmplPosition_m(pos[retargeter.driver(j)])).norm();
      pos_sum += e;
      r.max_joint_position_error_m = std::max(r.max_joint_position_error_m, e);
      ++pos_n;
    }
    for (const auto& [j, e] : r.bones) {
      const Eigen::Vector3d ds = s.jointPosition(e) - s.jointPosition(j);
      const Eigen::Vector3d db =
          retargeter.toSmplDirection(pos[retargeter.driver(e)] - pos[retargeter.driver(j)]);
      const double a = degrees(std::acos(std::clamp(ds.normalized().dot(db.normalized()), -1.0, 1.0)));
      dir_sum += a;
      r.max_bone_direction_error_deg = std::max(r.max_bone_direction_error_deg, a);
      ++dir_n;
    }
  }
  if (report) {
    r.mean_bone_direction_error_deg = dir_n ? dir_sum / dir_n : 0.0;
    r.mean_joint_position_error_m = pos_n ? pos_sum / pos_n : 0.0;
    *report = r;
  }
  return motion;
}

}  // namespace gp
