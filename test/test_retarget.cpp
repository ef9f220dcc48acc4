// Retargeting skeletons other than CMU's: BVH files written here in the Second Life / Poser and Mixamo conventions
// (and a minimal one with a single chest joint) from a known SMPL motion, read back through the shipped joint maps.
//
// The BVH is made so that each of its bones that is also an SMPL bone (both ends at SMPL joints that are parent and
// child) points exactly where the source SMPL motion's bone points: the retargeted motion is checked against the
// source, not against the retargeter's own report.

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/pose_gate.h"
#include "garment_prediction/core/body/rotation.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/motion/skeleton_frames.h"
#include "garment_prediction/core/util/error.h"
#include "test_util.h"

namespace {

/// A joint of a written skeleton: placed at an SMPL joint (plus `delta_m` in that joint's T-pose frame) and turned
/// by that SMPL joint's rotation.
struct SpecJoint {
  std::string name, parent;
  int smpl;
  Eigen::Vector3d delta_m = Eigen::Vector3d::Zero();
};

struct Convention {
  std::string name, map_path, order;  ///< order: the rotation channels, e.g. "XZY" for Xrotation Zrotation Yrotation
  double unit_m;                      ///< the file's length unit
  double facing_deg;                  ///< the file's world turned about up against SMPL's
  std::vector<SpecJoint> joints;      ///< parents first
  std::vector<int> left_out, shared;  ///< what the map should report
};

int smpl(const char* name) { return gp::smplJointIndex(name); }

/// Left and right of a limb chain: "l" / "r" prefixes (Second Life) or "Left" / "Right" (Mixamo) and SMPL names.
std::vector<SpecJoint> bothSides(const std::function<std::vector<SpecJoint>(const std::string&, const std::string&,
                                                                           double)>& side) {
  std::vector<SpecJoint> out = side("left", "l", 1.0);
  for (const SpecJoint& j : side("right", "r", -1.0)) out.push_back(j);
  return out;
}

Convention secondLife() {
  Convention c{"second_life", "config/joint_maps/second_life.yaml", "XZY", 0.0254, 90.0, {}, {}, {}};
  c.joints = {{"hip", "", smpl("pelvis")},      {"abdomen", "hip", smpl("spine1")}, {"chest", "abdomen", smpl("spine2")},
              {"neck", "chest", smpl("neck")},  {"head", "neck", smpl("head")},
              {"figureHair", "head", smpl("head"), {0, 0.12, 0}}};
  for (const SpecJoint& j : bothSides([](const std::string& s, const std::string& p, double) {
         return std::vector<SpecJoint>{{p + "Collar", "chest", smpl((s + "_collar").c_str())},
                                       {p + "Shldr", p + "Collar", smpl((s + "_shoulder").c_str())},
                                       {p + "ForeArm", p + "Shldr", smpl((s + "_elbow").c_str())},
                                       {p + "Hand", p + "ForeArm", smpl((s + "_wrist").c_str())},
                                       {p + "Thigh", "hip", smpl((s + "_hip").c_str())},
                                       {p + "Shin", p + "Thigh", smpl((s + "_knee").c_str())},
                                       {p + "Foot", p + "Shin", smpl((s + "_ankle").c_str())}};
       })) {
    c.joints.push_back(j);
  }
  c.left_out = {smpl("left_foot"), smpl("right_foot"), smpl("left_hand"), smpl("right_hand")};
  c.shared = {smpl("spine2")};
  return c;
}

Convention mixamo() {
  Convention c{"mixamo", "config/joint_maps/mixamo.yaml", "ZXY", 0.01, 0.0, {}, {}, {}};
  const std::string m = "mixamorig:";
  c.joints = {{m + "Hips", "", smpl("pelvis")},          {m + "Spine", m + "Hips", smpl("spine1")},
              {m + "Spine1", m + "Spine", smpl("spine2")}, {m + "Spine2", m + "Spine1", smpl("spine3")},
              {m + "Neck", m + "Spine2", smpl("neck")},    {m + "Head", m + "Neck", smpl("head")},
              {m + "HeadTop_End", m + "Head", smpl("head"), {0, 0.18, 0}}};
  for (const SpecJoint& j : bothSides([&](const std::string& s, const std::string&, double x) {
         const std::string S = s == "left" ? "Left" : "Right";
         std::vector<SpecJoint> v = {{m + S + "Shoulder", m + "Spine2", smpl((s + "_collar").c_str())},
                                     {m + S + "Arm", m + S + "Shoulder", smpl((s + "_shoulder").c_str())},
                                     {m + S + "ForeArm", m + S + "Arm", smpl((s + "_elbow").c_str())},
                                     {m + S + "Hand", m + S + "ForeArm", smpl((s + "_wrist").c_str())}};
         // Finger chains off the wrist: the middle finger starts at SMPL's hand joint.
         v.push_back({m + S + "HandThumb1", m + S + "Hand", smpl((s + "_wrist").c_str()), {x * 0.03, -0.01, 0.03}});
         v.push_back({m + S + "HandIndex1", m + S + "Hand", smpl((s + "_wrist").c_str()), {x * 0.09, 0, 0.02}});
         v.push_back({m + S + "HandMiddle1", m + S + "Hand", smpl((s + "_hand").c_str())});
         v.push_back({m + S + "HandMiddle2", m + S + "HandMiddle1", smpl((s + "_hand").c_str()), {x * 0.04, 0, 0}});
         v.push_back({m + S + "UpLeg", m + "Hips", smpl((s + "_hip").c_str())});
         v.push_back({m + S + "Leg", m + S + "UpLeg", smpl((s + "_knee").c_str())});
         v.push_back({m + S + "Foot", m + S + "Leg", smpl((s + "_ankle").c_str())});
         v.push_back({m + S + "ToeBase", m + S + "Foot", smpl((s + "_foot").c_str())});
         return v;
       })) {
    c.joints.push_back(j);
  }
  return c;
}

/// One chest joint for the three SMPL spine joints, no collars, toes or hands.
Convention minimal() {
  Convention c{"minimal", "", "ZYX", 1.0, -30.0, {}, {}, {}};
  c.joints = {{"Hips", "", smpl("pelvis")}, {"Chest", "Hips", smpl("spine1")}, {"Neck", "Chest", smpl("neck")},
              {"Head", "Neck", smpl("head")}};
  for (const SpecJoint& j : bothSides([](const std::string& s, const std::string& p, double) {
         return std::vector<SpecJoint>{{p + "Arm", "Chest", smpl((s + "_shoulder").c_str())},
                                       {p + "Elbow", p + "Arm", smpl((s + "_elbow").c_str())},
                                       {p + "Wrist", p + "Elbow", smpl((s + "_wrist").c_str())},
                                       {p + "Hip", "Hips", smpl((s + "_hip").c_str())},
                                       {p + "Knee", p + "Hip", smpl((s + "_knee").c_str())},
                                       {p + "Ankle", p + "Knee", smpl((s + "_ankle").c_str())}};
       })) {
    c.joints.push_back(j);
  }
  c.left_out = {smpl("left_foot"), smpl("right_foot"), smpl("left_collar"), smpl("right_collar"), smpl("left_hand"),
                smpl("right_hand")};
  c.shared = {smpl("spine1"), smpl("spine2")};
  return c;
}

/// A joint map naming every SMPL joint: the given ones, the rest left out ("~"), then `extra` YAML.
std::string mapYaml(const std::map<std::string, std::string>& joints, const std::string& extra = "") {
  std::string yaml = "joints:\n";
  for (const std::string& j : gp::smplJointNames()) yaml += "  " + j + ": " + (joints.count(j) ? joints.at(j) : "~") + "\n";
  return yaml + extra;
}

std::string minimalMap() {
  const std::string path = gp_test::tmpPath("minimal_map.yaml");
  std::ofstream(path) << "scale_m_per_unit: auto\n"
                      << mapYaml({{"pelvis", "Hips"}, {"spine1", "Chest"}, {"spine2", "Chest"}, {"spine3", "Chest"},
                                  {"neck", "Neck"}, {"head", "Head"}, {"left_shoulder", "lArm"},
                                  {"left_elbow", "lElbow"}, {"left_wrist", "lWrist"}, {"right_shoulder", "rArm"},
                                  {"right_elbow", "rElbow"}, {"right_wrist", "rWrist"}, {"left_hip", "lHip"},
                                  {"left_knee", "lKnee"}, {"left_ankle", "lAnkle"}, {"right_hip", "rHip"},
                                  {"right_knee", "rKnee"}, {"right_ankle", "rAnkle"}});
  return path;
}

Eigen::Matrix3d axisRotation(char axis, double rad) {
  const Eigen::Vector3d a = axis == 'X' ? Eigen::Vector3d::UnitX() : axis == 'Y' ? Eigen::Vector3d::UnitY()
                                                                                 : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(rad, a).toRotationMatrix();
}

/// Writes `frames` of the source motion as a BVH in convention `c` whose rest pose is the SMPL pose `rest`.
void writeBvh(const Convention& c, const gp::Motion& motion, const gp::SmplPose& rest, gp::SmplBody& body,
              const std::string& path) {
  const Eigen::Matrix3d W = axisRotation('Y', c.facing_deg * M_PI / 180.0);
  const gp::Skeleton S0 = body.skeleton(rest);
  const size_t n = c.joints.size();
  std::map<std::string, int> index;
  std::vector<int> parent(n, -1);
  std::vector<Eigen::Vector3d> rest_pos(n);
  for (size_t k = 0; k < n; ++k) {
    const SpecJoint& j = c.joints[k];
    index[j.name] = static_cast<int>(k);
    if (!j.parent.empty()) parent[k] = index.at(j.parent);
    rest_pos[k] = W * (S0.jointPosition(j.smpl) + S0.world_T_joint[j.smpl].linear() * j.delta_m) / c.unit_m;
  }
  const auto channels = [&](std::ostream& out) {
    for (const char a : c.order) out << ' ' << a << "rotation";
    out << '\n';
  };
  std::ostringstream h;
  h.precision(10);
  std::vector<size_t> file_order;  // the MOTION section follows the hierarchy, depth first
  std::function<void(size_t, int)> write = [&](size_t k, int depth) {
    file_order.push_back(k);
    const std::string pad(2 * depth, ' ');
    const Eigen::Vector3d offset = parent[k] < 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(rest_pos[k] - rest_pos[parent[k]]);
    h << pad << (parent[k] < 0 ? "ROOT " : "JOINT ") << c.joints[k].name << '\n' << pad << "{\n";
    h << pad << "  OFFSET " << offset.x() << ' ' << offset.y() << ' ' << offset.z() << '\n' << pad << "  CHANNELS ";
    if (parent[k] < 0) h << "6 Xposition Yposition Zposition";
    else h << 3;
    channels(h);
    bool leaf = true;
    for (size_t child = k + 1; child < n; ++child) {
      if (parent[child] == static_cast<int>(k)) leaf = false, write(child, depth + 1);
    }
    if (leaf) {
      // As exported files have them: along the SMPL bone the joint starts, else up.
      const int s = c.joints[k].smpl, e = gp::kSmplBoneChild[s];
      const Eigen::Vector3d end = e >= 0 && c.joints[k].delta_m.isZero()
                                      ? Eigen::Vector3d(W * (S0.jointPosition(e) - S0.jointPosition(s)) / c.unit_m)
                                      : Eigen::Vector3d(0, 0.05 / c.unit_m, 0);
      h << pad << "  End Site\n" << pad << "  {\n" << pad << "    OFFSET " << end.x() << ' ' << end.y() << ' ' << end.z()
        << '\n' << pad << "  }\n";
    }
    h << pad << "}\n";
  };
  write(0, 0);
  h << "MOTION\nFrames: " << motion.frames.size() << "\nFrame Time: " << 1.0 / motion.fps << '\n';
  const int a0 = c.order[0] - 'X', a1 = c.order[1] - 'X', a2 = c.order[2] - 'X';
  for (const gp::SmplPose& p : motion.frames) {
    const gp::Skeleton S = body.skeleton(p);
    std::vector<Eigen::Matrix3d> G(n);
    for (size_t k = 0; k < n; ++k) {
      const int s = c.joints[k].smpl;
      G[k] = W * S.world_T_joint[s].linear() * S0.world_T_joint[s].linear().transpose() * W.transpose();
    }
    const Eigen::Vector3d root = W * S.jointPosition(c.joints[0].smpl) / c.unit_m;
    h << root.x() << ' ' << root.y() << ' ' << root.z();
    for (const size_t k : file_order) {
      const Eigen::Matrix3d local = parent[k] < 0 ? G[k] : Eigen::Matrix3d(G[parent[k]].transpose() * G[k]);
      const Eigen::Vector3d e = local.eulerAngles(a0, a1, a2) * 180.0 / M_PI;
      h << ' ' << e[0] << ' ' << e[1] << ' ' << e[2];
    }
    h << '\n';
  }
  std::ofstream(path) << "HIERARCHY\n" << h.str();
}

gp::Motion sourceMotion(const gp::SmplBody& body) {
  gp::MotionSourceConfig config;
  config.procedural.duration_s = 2.0;
  config.procedural.fps = 30;
  config.procedural.seed = 3;
  return gp::openMotion("procedural:random", body, config);
}

/// SMPL bones whose ends are both skeleton joints placed at those SMPL joints, parent and child on both sides.
std::vector<std::pair<int, int>> directBones(const Convention& c) {
  std::vector<std::pair<int, int>> bones;
  for (const SpecJoint& j : c.joints) {
    if (j.parent.empty() || !j.delta_m.isZero()) continue;
    for (const SpecJoint& p : c.joints) {
      if (p.name == j.parent && p.delta_m.isZero() && gp::kSmplParents[j.smpl] == p.smpl) bones.emplace_back(p.smpl, j.smpl);
    }
  }
  return bones;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

class Conventions : public testing::TestWithParam<Convention> {};

TEST_P(Conventions, RetargetedBonesFollowTheSourceMotion) {
  const Convention c = GetParam();
  gp::SmplBody body(gp_test::mannequin());
  const gp::Motion source = sourceMotion(body);
  const std::string bvh = gp_test::tmpPath(c.name + ".bvh");
  writeBvh(c, source, gp::SmplPose(), body, bvh);
  gp::MotionSourceConfig config;
  config.joint_map_path = c.map_path.empty() ? minimalMap() : gp_test::sourcePath(c.map_path);
  gp::RetargetReport report;
  const gp::Motion m = gp::openMotion(bvh, body, config, &report);
  ASSERT_EQ(m.frames.size(), source.frames.size());

  // The report: only bones both skeletons have (none of zero length), the filled-in joints named.
  std::printf("%s: %zu bones, bone direction error mean %.2e max %.2e deg, scale %.5f m/unit\n", c.name.c_str(),
              report.bones.size(), report.mean_bone_direction_error_deg, report.max_bone_direction_error_deg,
              report.scale_m_per_unit);
  EXPECT_LT(report.max_bone_direction_error_deg, 1.0);
  EXPECT_NEAR(report.scale_m_per_unit, c.unit_m, 1e-6 * c.unit_m);
  EXPECT_EQ(report.left_out, c.left_out);
  EXPECT_EQ(report.shared, c.shared);
  for (const auto& [j, e] : report.bones) {
    EXPECT_GT((body.restJoints().row(e) - body.restJoints().row(j)).norm(), 0.01) << gp::smplJointNames()[j];
  }

  // Against the source: every direct bone, the root's path, the split chain and the left-out joints.
  const std::vector<std::pair<int, int>> bones = directBones(c);
  ASSERT_GE(bones.size(), 9u);
  double worst = 0.0;
  for (size_t f = 0; f < m.frames.size(); ++f) {
    ASSERT_EQ(gp::checkPose(m.frames[f]), "") << "frame " << f;
    const gp::Skeleton s = body.skeleton(m.frames[f]), t = body.skeleton(source.frames[f]);
    for (const auto& [a, b] : bones) {
      if (f == 5) std::printf("  %s->%s %.3f\n", gp::smplJointNames()[a].c_str(), gp::smplJointNames()[b].c_str(), angleDeg(s.jointPosition(b) - s.jointPosition(a), t.jointPosition(b) - t.jointPosition(a)));
      worst = std::max(worst, angleDeg(s.jointPosition(b) - s.jointPosition(a), t.jointPosition(b) - t.jointPosition(a)));
    }
    ASSERT_LT((s.jointPosition(0) - t.jointPosition(0)).norm(), 1e-6) << "frame " << f;
    for (const int j : c.left_out) ASSERT_LT(m.frames[f].jointAxisAngle(j).norm(), 1e-9) << gp::smplJointNames()[j];
    for (const int j : c.shared) {
      // Equal shares along the chain: this joint's local rotation equals its bone child's.
      const int next = gp::kSmplBoneChild[j];
      ASSERT_LT(gp::rotationAngleBetween(gp::axisAngleToMatrix(m.frames[f].jointAxisAngle(j)),
                                         gp::axisAngleToMatrix(m.frames[f].jointAxisAngle(next))),
                1e-6)
          << gp::smplJointNames()[j] << " frame " << f;
    }
  }
  EXPECT_LT(worst, 1e-3) << "direct bones";
}

INSTANTIATE_TEST_SUITE_P(Skeletons, Conventions, testing::Values(secondLife(), mixamo(), minimal()),
                         [](const testing::TestParamInfo<Convention>& i) { return i.param.name; });

TEST(Retarget, ARestCorrectionRecoversATwistTheBonesCannotShow) {
  // A Second Life file whose rest pose has the left arm lowered 40 degrees and the forearm twisted 30 degrees about
  // its bone: the bones show the lowering (the alignment finds it), not the twist. With the twist as the elbow's
  // correction in the map the elbow's world rotation is the source's at every frame; without it, 30 degrees off.
  // Applied on the wrong side of the alignment (R_c * A_j) the correction would turn the bones instead.
  const Convention c = secondLife();
  gp::SmplBody body(gp_test::mannequin());
  const gp::Motion source = sourceMotion(body);
  const int shoulder = smpl("left_shoulder"), elbow = smpl("left_elbow");
  const Eigen::Vector3d forearm =
      (body.restJoints().row(smpl("left_wrist")) - body.restJoints().row(elbow)).transpose().normalized();
  // Lowered about an axis across the forearm, so the smallest rotation between the rest bones is the lowering.
  gp::SmplPose rest;
  rest.pose_rad.segment<3>(3 * shoulder) = -40.0 * M_PI / 180.0 * forearm.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d twist = 30.0 * M_PI / 180.0 * forearm;
  rest.pose_rad.segment<3>(3 * elbow) = twist;
  const std::string bvh = gp_test::tmpPath("second_life_twisted.bvh");
  writeBvh(c, source, rest, body, bvh);
  const gp::BvhClip clip = gp::loadBvh(bvh);
  gp::JointMap map = gp::loadJointMap(gp_test::sourcePath(c.map_path));
  const auto worstElbowDeg = [&](const gp::JointMap& jm, double* bone_error_deg) {
    gp::RetargetReport r;
    const gp::Motion m = gp::retargetBvh(clip, jm, body, &r);
    *bone_error_deg = r.max_bone_direction_error_deg;
    double worst = 0.0;
    for (size_t f = 0; f < m.frames.size(); ++f) {
      const gp::Skeleton s = body.skeleton(m.frames[f]), t = body.skeleton(source.frames[f]);
      worst = std::max(worst, gp::rotationAngleBetween(s.world_T_joint[elbow].linear(), t.world_T_joint[elbow].linear()));
    }
    return worst * 180.0 / M_PI;
  };
  double bones_plain = 0.0, bones_corrected = 0.0;
  const double plain = worstElbowDeg(map, &bones_plain);
  map.rest_correction_rad[elbow] = twist;
  const double corrected = worstElbowDeg(map, &bones_corrected);
  EXPECT_NEAR(plain, 30.0, 0.01);
  EXPECT_LT(corrected, 1e-4);
  EXPECT_LT(bones_plain, 1e-3);
  EXPECT_LT(bones_corrected, 1e-3);
}

TEST(JointMap, MapsThatCannotWorkAreRefusedByName) {
  const std::string path = gp_test::tmpPath("refused_map.yaml");
  const auto refused = [&](const std::string& yaml, const std::string& expected) {
    std::ofstream(path) << yaml;
    try {
      gp::loadJointMap(path);
      ADD_FAILURE() << "accepted:\n" << yaml;
    } catch (const gp::FileError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("refused_map.yaml"), std::string::npos) << e.what();
    }
  };
  using Joints = std::map<std::string, std::string>;
  const Joints hips = {{"pelvis", "H"}, {"left_hip", "L"}, {"right_hip", "R"}};
  const auto with = [&](Joints more) {
    more.insert(hips.begin(), hips.end());
    return more;
  };
  refused("joints:\n  pelvis: Hips\n  left_hip: L\n", "'right_hip' is not mapped");  // a cut or mistyped file
  refused(mapYaml({{"left_hip", "L"}, {"right_hip", "R"}}), "'pelvis' must be mapped");
  refused(mapYaml(with({{"spine1", "C"}, {"spine3", "C"}})), "'spine1' and 'spine3' share");  // spine2 between
  refused(mapYaml(with({{"left_collar", "C"}, {"right_collar", "C"}})), "share");             // siblings
  refused(mapYaml(with({{"spine3", "C"}, {"left_collar", "C"}})), "share");  // spine3's bone runs to the neck
  refused(mapYaml(hips, "rest_correction_deg:\n  head: [0, 10, 0]\n"), "'head': the joint is left out");
  refused(mapYaml(with({{"spine1", "C"}, {"spine2", "C"}}), "rest_correction_deg:\n  spine1: [0, 10, 0]\n"), "top joint");
  refused(mapYaml(hips, "up_axis: w\n"), "axis");
  refused(mapYaml(hips, "scale: 2\n"), "unknown key 'scale'");
  refused(mapYaml(with({{"neck", "[a, b]"}})), "joints.neck");
  std::ofstream(path) << mapYaml(hips);  // the smallest map that works
  EXPECT_NO_THROW(gp::loadJointMap(path));
  refused(mapYaml(hips) + "  tail: T\n", "'tail' is not a SMPL joint");
}

TEST(Retarget, AMappedJointThatIsNotBelowItsBoneStartIsRefused) {
  // Left knee mapped onto CMU's (unmapped) Neck: no skeleton bone runs from the left thigh to it.
  gp::SmplBody body(gp_test::mannequin());
  const gp::BvhClip clip = gp::loadBvh("/usr/share/assimp/models/BVH/01_01.bvh");
  gp::JointMap map = gp::loadJointMap(gp_test::sourcePath("config/joint_maps/cmu.yaml"));
  map.skeleton_joint[smpl("left_knee")] = "Neck";
  try {
    gp::retargetBvh(clip, map, body);
    FAIL() << "accepted";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not below 'LeftUpLeg'"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

/// Frame f of a clip as world transforms per joint (what tf gives), each frame's axes turned by `axes[k]`.
std::vector<Eigen::Isometry3d> worldFrames(const gp::BvhClip& clip, int f, const std::vector<Eigen::Quaterniond>& axes) {
  std::vector<Eigen::Quaterniond> R;
  const std::vector<Eigen::Vector3d> P = gp::bvhForwardKinematics(clip, f, &R);
  std::vector<Eigen::Isometry3d> T(P.size(), Eigen::Isometry3d::Identity());
  for (size_t k = 0; k < P.size(); ++k) {
    T[k].linear() = (R[k] * axes[k]).toRotationMatrix();
    T[k].translation() = P[k];
  }
  return T;
}

double worstJointDeg(const gp::SmplPose& a, const gp::SmplPose& b) {
  double worst = 0.0;
  for (int j = 0; j < gp::kNumJoints; ++j) {
    worst = std::max(worst, gp::rotationAngleBetween(gp::axisAngleToMatrix(a.jointAxisAngle(j)),
                                                     gp::axisAngleToMatrix(b.jointAxisAngle(j))));
  }
  return worst * 180.0 / M_PI;
}

TEST(SkeletonFrames, EitherRestPoseGivesTheBvhPathsPoses) {
  // CMU 01_01 as world frames. zero: the rest skeleton from each frame's translation in its parent, as a BVH on
  // tf has it. first: frames whose axes are turned arbitrarily against their bones (as a pose estimator's are),
  // calibrated on a snapshot of the rest pose; the zero rule on those frames reads the offsets turned and fails.
  gp::SmplBody body(gp_test::mannequin());
  const gp::BvhClip clip = gp::loadBvh("/usr/share/assimp/models/BVH/01_01.bvh");
  const gp::JointMap map = gp::loadJointMap(gp_test::sourcePath("config/joint_maps/cmu.yaml"));
  const gp::Motion direct = gp::retargetBvh(clip, map, body);
  const std::vector<Eigen::Quaterniond> identity(clip.numJoints(), Eigen::Quaterniond::Identity());
  std::vector<Eigen::Quaterniond> turned(clip.numJoints());
  for (int k = 0; k < clip.numJoints(); ++k) {
    turned[k] = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 + 0.1 * k, Eigen::Vector3d(1, k % 3, 2).normalized()));
  }
  const auto run = [&](gp::RestPoseSource rest, const std::vector<Eigen::Quaterniond>& axes, int calibration_frame) {
    gp::SkeletonFrames frames(clip.names, clip.parents, rest);
    const gp::Retargeter retargeter(frames.calibrate(worldFrames(clip, calibration_frame, axes)), map, body);
    double worst = 0.0;
    std::vector<Eigen::Quaterniond> rotations;
    gp::SmplPose pose;
    for (const int f : {1, 400, 1200, 2700}) {
      const std::vector<Eigen::Isometry3d> T = worldFrames(clip, f, axes);
      frames.rotations(T, rotations);
      retargeter.retarget(rotations, T[retargeter.rootJoint()].translation(), pose);
      worst = std::max(worst, worstJointDeg(pose, direct.frames[f]));
    }
    return worst;
  };
  EXPECT_LT(run(gp::RestPoseSource::kZeroRotations, identity, 500), 1e-4);  // any snapshot gives the offsets
  EXPECT_LT(run(gp::RestPoseSource::kFirstSnapshot, turned, -1), 1e-4);  // acos resolution: ~1e-6 deg
  EXPECT_GT(run(gp::RestPoseSource::kZeroRotations, turned, -1), 10.0);
  EXPECT_GT(run(gp::RestPoseSource::kFirstSnapshot, identity, 500), 10.0);  // calibrated on a pose that is not the rest
  EXPECT_THROW(gp::parseRestPoseSource("t_pose"), gp::InputError);
  gp::SkeletonFrames frames(clip.names, clip.parents, gp::RestPoseSource::kZeroRotations);
  std::vector<Eigen::Isometry3d> bad = worldFrames(clip, 10, identity);
  bad[5].linear() *= 2.0;  // not rigid
  EXPECT_THROW(frames.calibrate(bad), gp::InputError);
}

}  // namespace
