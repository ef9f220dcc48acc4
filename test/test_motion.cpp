// Motion: BVH import and retargeting of the CMU files, procedural motions, playback interpolation.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "garment_prediction/core/motion/bvh_clip.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/motion/motion_variation.h"
#include "garment_prediction/core/motion/pose_playback.h"
#include "garment_prediction/core/motion/retarget.h"
#include "garment_prediction/core/body/pose_gate.h"
#include "garment_prediction/core/body/rotation.h"
#include "test_util.h"

namespace {

const std::string kCmu01 = "/usr/share/assimp/models/BVH/01_01.bvh";
const std::string kCmu03 = "/usr/share/assimp/models/BVH/01_03.bvh";

/// Frame `f` of a BVH file's MOTION section, read as plain numbers (independent of assimp).
std::vector<double> rawFrame(const std::string& path, int f) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("MOTION", 0) != 0) {
  }
  std::getline(in, line);  // Frames:
  std::getline(in, line);  // Frame Time:
  for (int i = 0; i <= f; ++i) std::getline(in, line);
  std::istringstream s(line);
  std::vector<double> v;
  for (double x; s >> x;) v.push_back(x);
  return v;
}

double deg(double d) { return d * M_PI / 180.0; }

TEST(Bvh, AssimpRotationsFollowTheFileChannels) {
  const gp::BvhClip clip = gp::loadBvh(kCmu01);
  EXPECT_EQ(clip.numFrames(), 2752);
  EXPECT_NEAR(clip.fps, 120.0, 0.01);
  const int thigh = clip.jointIndex("LeftUpLeg");
  ASSERT_GE(thigh, 0);
  for (int f : {1, 500, 2000}) {
    const std::vector<double> raw = rawFrame(kCmu01, f);
    ASSERT_EQ(raw.size(), 6u + 3u * 30u);
    // Channel layout: Hips (6: position, Z Y X rotation), LHipJoint (3), then LeftUpLeg (Z Y X rotation).
    const Eigen::Quaterniond expected(Eigen::AngleAxisd(deg(raw[9]), Eigen::Vector3d::UnitZ()) *
                                      Eigen::AngleAxisd(deg(raw[10]), Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(deg(raw[11]), Eigen::Vector3d::UnitX()));
    EXPECT_LT(expected.angularDistance(clip.local_rotations[f][thigh]), 1e-5) << "frame " << f;
    EXPECT_LT((clip.root_positions[f] - Eigen::Vector3d(raw[0], raw[1], raw[2])).norm(), 1e-4);
  }
}

class CmuRetarget : public testing::TestWithParam<std::string> {};

TEST_P(CmuRetarget, PosesAreFiniteAndBonesTrackTheBvh) {
  gp::SmplBody body(gp_test::mannequin());
  gp::MotionSourceConfig config;
  config.joint_map_path = gp_test::sourcePath("config/joint_maps/cmu.yaml");
  gp::RetargetReport report;
  const gp::Motion m = gp::openMotion(GetParam(), body, config, &report);
  ASSERT_GT(m.frames.size(), 2000u);
  EXPECT_NEAR(m.fps, 120.0, 0.01);
  for (size_t f = 0; f < m.frames.size(); ++f) ASSERT_EQ(gp::checkPose(m.frames[f]), "") << "frame " << f;
  // Every mapped SMPL bone points where the BVH bone points, at every frame (tolerance reached: ~2e-6 deg).
  EXPECT_LT(report.max_bone_direction_error_deg, 1e-3);
  // CMU's rest pose has legs splayed ~20 deg and raised collars: the rest alignment must be non-trivial.
  EXPECT_GT(report.max_rest_alignment_deg, 10.0);
  // Metric scale from the leg length: the CMU units are about 5.6 cm.
  EXPECT_GT(report.scale_m_per_unit, 0.045);
  EXPECT_LT(report.scale_m_per_unit, 0.065);
  // The figure stands on the floor: lowest body point near y = 0 in the first frame.
  gp::MatrixX3dR V;
  body.posedVertices(m.frames[0], body.skeleton(m.frames[0]), V);
  EXPECT_NEAR(V.col(1).minCoeff(), 0.0, 0.08);
}

INSTANTIATE_TEST_SUITE_P(CmuFiles, CmuRetarget, testing::Values(kCmu01, kCmu03));

TEST(Bvh, MalformedFilesFailClearly) {
  const std::string garbage = gp_test::tmpPath("garbage.bvh");
  std::ofstream(garbage) << "this is not a bvh file\n";
  try {
    gp::loadBvh(garbage);
    FAIL() << "garbage accepted";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.bvh"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gp::loadBvh(gp_test::tmpPath("does_not_exist.bvh")), gp::FileError);
  // Truncated: hierarchy only, motion cut after the header.
  std::ifstream in(kCmu01);
  std::ostringstream head;
  for (std::string line; std::getline(in, line);) {
    head << line << "\n";
    if (line.rfind("Frame Time", 0) == 0) break;
  }
  const std::string truncated = gp_test::tmpPath("truncated.bvh");
  std::ofstream(truncated) << head.str() << "1.0 2.0 3.0\n";
  EXPECT_THROW(gp::loadBvh(truncated), gp::FileError);
}

/// A BVH file of the given hierarchy and motion lines, in the test scratch directory.
std::string bvhFile(const std::string& name, const std::string& hierarchy, const std::string& motion, int frames) {
  const std::string path = gp_test::tmpPath(name);
  std::ofstream(path) << "HIERARCHY\n" << hierarchy << "MOTION\nFrames: " << frames << "\nFrame Time: 0.1\n" << motion;
  return path;
}

// The format's variants CMU's files do not use. Fails if a root without position channels is refused or does not
// stay at its offset, if a joint's position channels are ignored (its child would stay at the offset) or added to
// the offset, if the channel order is not the file's, or if one frame or an end site is refused.
TEST(Bvh, LoadsTheFormatsVariants) {
  const std::string hierarchy =
      "ROOT Hips\n{\n OFFSET 1 2 3\n CHANNELS 3 Xrotation Yrotation Zrotation\n"
      " JOINT Chest\n {\n  OFFSET 0 10 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Neck\n  {\n   OFFSET 0 5 0\n   CHANNELS 3 Yrotation Xrotation Zrotation\n"
      "   End Site\n   {\n    OFFSET 0 2 0\n   }\n  }\n }\n}\n";
  const std::string motion = "0 0 0  0 10 0 0 0 0  0 0 0\n"
                             "90 0 0  1 12 0 30 0 0  0 0 45\n";
  const gp::BvhClip clip = gp::loadBvh(bvhFile("variants.bvh", hierarchy, motion, 2));
  ASSERT_EQ(clip.numFrames(), 2);
  const int hips = clip.jointIndex("Hips"), chest = clip.jointIndex("Chest"), neck = clip.jointIndex("Neck");
  ASSERT_GE(neck, 0);
  ASSERT_GE(clip.jointIndex("EndSite_Neck"), 0);
  EXPECT_EQ(clip.root_positions[1], Eigen::Vector3d(1, 2, 3)) << "a root without position channels stays put";
  const Eigen::Quaterniond hips_rot(Eigen::AngleAxisd(deg(90), Eigen::Vector3d::UnitX()));
  EXPECT_LT(clip.local_rotations[1][hips].angularDistance(hips_rot), 1e-5);
  const Eigen::Quaterniond chest_rot(Eigen::AngleAxisd(deg(30), Eigen::Vector3d::UnitZ()));
  EXPECT_LT(clip.local_rotations[1][chest].angularDistance(chest_rot), 1e-5) << "channels in the file's order";
  const std::vector<Eigen::Vector3d> at = gp::bvhForwardKinematics(clip, 1);
  // The chest at its position channels (1, 12, 0) from the hips, turned with them about x: (1, 0, 12) from (1, 2, 3).
  EXPECT_LT((at[chest] - Eigen::Vector3d(2, 2, 15)).norm(), 1e-4) << at[chest].transpose();
  // The neck 5 along the chest's y, which the hips turned onto z and the chest's 30 degrees about z tilted.
  const Eigen::Vector3d neck_want = at[chest] + hips_rot * chest_rot * Eigen::Vector3d(0, 5, 0);
  EXPECT_LT((at[neck] - neck_want).norm(), 1e-4) << at[neck].transpose();
  const std::vector<Eigen::Vector3d> first = gp::bvhForwardKinematics(clip, 0);
  EXPECT_LT((first[chest] - Eigen::Vector3d(1, 12, 3)).norm(), 1e-4) << "frame 0: the offset as the positions";

  // One frame.
  const gp::BvhClip one = gp::loadBvh(bvhFile("one_frame.bvh", hierarchy, "0 0 0  0 10 0 0 0 0  0 0 0\n", 1));
  EXPECT_EQ(one.numFrames(), 1);
  // Positions without rotations on a joint: assimp's reader drops them; refused by name, not silently ignored.
  const std::string positions_only =
      "ROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
      " JOINT Chest\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
      "  End Site\n  {\n   OFFSET 0 2 0\n  }\n }\n}\n";
  try {
    gp::loadBvh(bvhFile("positions_only.bvh", positions_only, "0 0 0 0 0 0 0 10 0\n0 0 0 0 0 0 0 11 0\n", 2));
    FAIL() << "a joint's dropped positions accepted";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("'Chest'"), std::string::npos) << e.what();
  }
}

TEST(JointMap, MissingOrUnknownJointsAreNamed) {
  const std::string path = gp_test::tmpPath("bad_map.yaml");
  std::ofstream(path) << "joints:\n  pelvis: Hips\n";
  try {
    gp::loadJointMap(path);
    FAIL();
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("left_hip"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "joints:\n  tail: Hips\n";
  EXPECT_THROW(gp::loadJointMap(path), gp::FileError);
  EXPECT_NO_THROW(gp::loadJointMap(gp_test::sourcePath("config/joint_maps/cmu.yaml")));
}

TEST(Retarget, TheScaleComesFromTheLegBonesBothSkeletonsHave) {
  // CMU 01_01 with each hip mapped onto its knee's BVH joint: the thigh is gone from the BVH side, so it must
  // leave the scale on both sides (shins only). Halving the BVH's leg would about double the scale; with the
  // whole leg on one joint the scale cannot be found, and the error says so instead of an infinite scale.
  gp::SmplBody body(gp_test::mannequin());
  const gp::BvhClip clip = gp::loadBvh(kCmu01);
  gp::JointMap map = gp::loadJointMap(gp_test::sourcePath("config/joint_maps/cmu.yaml"));
  gp::RetargetReport full, merged;
  gp::retargetBvh(clip, map, body, &full);
  gp::JointMap hips_on_knees = map;
  hips_on_knees.skeleton_joint[1] = map.skeleton_joint[4];
  hips_on_knees.skeleton_joint[2] = map.skeleton_joint[5];
  gp::retargetBvh(clip, hips_on_knees, body, &merged);
  ASSERT_TRUE(std::isfinite(merged.scale_m_per_unit));
  // Same body, same clip: the two scales differ only by how the shins compare with the whole legs on each side.
  EXPECT_NEAR(merged.scale_m_per_unit / full.scale_m_per_unit, 1.0, 0.25);
  gp::JointMap one_place = map;
  for (const int j : {4, 7}) one_place.skeleton_joint[j] = map.skeleton_joint[1];  // knee and ankle on the hip
  for (const int j : {5, 8}) one_place.skeleton_joint[j] = map.skeleton_joint[2];
  try {
    gp::retargetBvh(clip, one_place, body);
    FAIL() << "a map with each leg on one joint gave a scale";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scale_m_per_unit"), std::string::npos) << e.what();
  }
}

TEST(Retarget, TheBoxingCaptureFollowsItsBonesThroughTheMotionAnalysisMap) {
  // Assimp's Boxing_Toes capture (a T-pose skeleton of Hips, Ab, Chest, ... LeftToes), which the dataset plan
  // trains on through config/joint_maps/motion_analysis.yaml: every bone both skeletons have is followed, the
  // hands are left out, the chest is shared by spine2 and spine3, and the rest poses are near each other; the same
  // map with the arms' sides swapped is refused by name.
  gp::SmplBody body(gp_test::mannequin());
  const gp::BvhClip clip = gp::loadBvh("/usr/share/assimp/models/BVH/Boxing_Toes.bvh");
  const gp::JointMap map = gp::loadJointMap(gp_test::sourcePath("config/joint_maps/motion_analysis.yaml"));
  gp::RetargetReport report;
  const gp::Motion motion = gp::retargetBvh(clip, map, body, &report);
  EXPECT_GT(motion.frames.size(), 3000u);
  EXPECT_EQ(report.bones.size(), 15u);
  EXPECT_LT(report.max_bone_direction_error_deg, 1e-4);
  EXPECT_LT(report.max_rest_alignment_deg, 30.0);
  EXPECT_EQ(report.left_out, (std::vector<int>{22, 23}));
  EXPECT_FALSE(report.shared.empty());
  gp::JointMap swapped = map;
  std::swap(swapped.skeleton_joint[16], swapped.skeleton_joint[17]);  // the shoulders
  std::swap(swapped.skeleton_joint[18], swapped.skeleton_joint[19]);  // the elbows
  try {
    gp::retargetBvh(clip, swapped, body);
    ADD_FAILURE() << "a map with the arms' sides swapped was taken";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("RightShoulder"), std::string::npos) << e.what();
  }
}

TEST(Procedural, MotionsAreValidPeriodicAndDeterministic) {
  for (const auto kind : {gp::ProceduralKind::kWalk, gp::ProceduralKind::kArmRaise, gp::ProceduralKind::kRandom}) {
    gp::ProceduralConfig c;
    c.kind = kind;
    c.fps = 30;
    c.duration_s = 6;
    c.cycle_s = 1.0;
    const gp::Motion a = gp::makeProceduralMotion(c);
    const gp::Motion b = gp::makeProceduralMotion(c);
    ASSERT_EQ(a.frames.size(), 181u);
    for (size_t f = 0; f < a.frames.size(); ++f) {
      ASSERT_EQ(gp::checkPose(a.frames[f]), "");
      ASSERT_EQ(a.frames[f].pose_rad, b.frames[f].pose_rad);
    }
    if (kind != gp::ProceduralKind::kRandom) {
      // One cycle later (30 frames) the pose repeats.
      EXPECT_LT((a.frames[10].pose_rad - a.frames[40].pose_rad).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
  gp::ProceduralConfig c;
  c.kind = gp::ProceduralKind::kRandom;
  const gp::Motion r0 = gp::makeProceduralMotion(c);
  c.seed = 1;
  const gp::Motion r1 = gp::makeProceduralMotion(c);
  EXPECT_GT((r0.frames[50].pose_rad - r1.frames[50].pose_rad).norm(), 0.1);
  c.fps = 0;
  EXPECT_THROW(gp::makeProceduralMotion(c), gp::InputError);
}

/// True if R = Rx(a) Ry(b) Rz(c) for some intrinsic x-y-z angles inside [lo, hi] (both solutions of the
/// decomposition are tried: the elbow's y range passes pi / 2).
bool eulerInsideBox(const Eigen::Matrix3d& R, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Eigen::Vector3d& e) {
  const double b1 = std::asin(std::clamp(R(0, 2), -1.0, 1.0));
  for (const double b : {b1, (b1 >= 0 ? M_PI : -M_PI) - b1}) {
    const double cb = std::cos(b);
    e = Eigen::Vector3d(std::atan2(-R(1, 2) / cb, R(2, 2) / cb), b, std::atan2(-R(0, 1) / cb, R(0, 0) / cb));
    if ((e.array() >= lo.array() - 1e-6).all() && (e.array() <= hi.array() + 1e-6).all()) return true;
  }
  return false;
}

TEST(Procedural, RandomMotionStaysInsideJointLimits) {
  gp::ProceduralConfig c;
  c.kind = gp::ProceduralKind::kRandom;
  c.duration_s = 20;
  const gp::Motion m = gp::makeProceduralMotion(c);
  // Every joint's rotation decomposes into Euler angles inside its limit box on every axis (the arms' z box
  // shifted by their hanging bias). One axis outside its box fails, however small the others are.
  const double bias = 0.5 * std::min(1.0, c.intensity);
  Eigen::Vector3d widest = Eigen::Vector3d::Zero();
  for (int j = 0; j < gp::kNumJoints; ++j) {
    Eigen::Vector3d lo, hi, e;
    gp::smplJointLimits(j, lo, hi);
    if (j == 16 || j == 17) {
      lo.z() += j == 16 ? -bias : bias;
      hi.z() += j == 16 ? -bias : bias;
    }
    for (const gp::SmplPose& p : m.frames) {
      ASSERT_TRUE(eulerInsideBox(gp::axisAngleToMatrix(p.jointAxisAngle(j)), lo, hi, e))
          << gp::smplJointNames()[j] << ": " << e.transpose() << " outside [" << lo.transpose() << "] - ["
          << hi.transpose() << "]";
      if (j == 18) widest = widest.cwiseMax(e.cwiseAbs());
    }
  }
  EXPECT_GT(widest.y(), 1.0) << "the elbow hardly moved: the test would pass on a still motion";
}

TEST(Motion, CalibrationStartFrameIsDroppedAndPlaybackIsContinuous) {
  gp::SmplBody body(gp_test::mannequin());
  const gp::BvhClip clip = gp::loadBvh(kCmu01);
  gp::Motion m = gp::retargetBvh(clip, gp::loadJointMap(gp_test::sourcePath("config/joint_maps/cmu.yaml")), body);
  // CMU 01_01 starts with a calibration frame: from it to the next the left elbow turns ~2.3 rad in 1/120 s.
  EXPECT_GT(gp::jointSpeedRadS(m, 0), 100.0);
  EXPECT_EQ(gp::dropDiscontinuousStart(m), 1);
  double fastest = 0.0;
  for (size_t f = 0; f + 1 < m.frames.size(); ++f) fastest = std::max(fastest, gp::jointSpeedRadS(m, f));
  // The rest of the clip has no such jump (its fastest joints, toes at foot strikes, reach ~50 rad/s).
  EXPECT_LT(fastest, 60.0);
  // A clip cut to start at its fastest frame (mid-stride, above the 30 rad/s floor) loses nothing: with a plain
  // speed threshold it lost its leading frames silently.
  size_t fastest_frame = 0;
  for (size_t f = 0; f + 1 < m.frames.size(); ++f) {
    if (gp::jointSpeedRadS(m, f) > gp::jointSpeedRadS(m, fastest_frame)) fastest_frame = f;
  }
  gp::Motion cut = m;
  cut.frames.erase(cut.frames.begin(), cut.frames.begin() + static_cast<long>(fastest_frame));
  ASSERT_GT(gp::jointSpeedRadS(cut, 0), 30.0);
  EXPECT_EQ(gp::dropDiscontinuousStart(cut), 0);
  // Two calibration frames in front of it are both dropped.
  gp::Motion doubled = cut;
  doubled.frames.insert(doubled.frames.begin(), 2, gp::SmplPose());
  doubled.frames[1].pose_rad[3 * 18 + 1] = 2.0;
  EXPECT_EQ(gp::dropDiscontinuousStart(doubled), 2);
  EXPECT_EQ(doubled.frames.size(), cut.frames.size());
  // Ping-pong playback turns around without a jump.
  const double d = m.durationS();
  EXPECT_LT((m.samplePingPong(d - 1e-4).pose_rad - m.samplePingPong(d + 1e-4).pose_rad).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_EQ(m.samplePingPong(2.0 * d).pose_rad, m.frames.front().pose_rad);
}

TEST(Motion, SampleInterpolatesAndLoops) {
  gp::Motion m;
  m.fps = 10;
  m.frames.resize(3);
  m.frames[1].pose_rad.segment<3>(3 * 18) = Eigen::Vector3d(0, 1.0, 0);
  m.frames[1].trans_m = Eigen::Vector3d(1, 0, 0);
  m.frames[2] = m.frames[1];
  EXPECT_EQ(m.sample(0.1, false).pose_rad, m.frames[1].pose_rad);
  const gp::SmplPose half = m.sample(0.05, false);
  EXPECT_NEAR(half.jointAxisAngle(18).y(), 0.5, 1e-9);
  EXPECT_NEAR(half.trans_m.x(), 0.5, 1e-12);
  EXPECT_NEAR(m.sample(0.2 + 0.05, true).jointAxisAngle(18).y(), 0.5, 1e-9);  // wraps to 0.05
  EXPECT_EQ(m.sample(99.0, false).pose_rad, m.frames[2].pose_rad);            // clamps
}

TEST(MotionVariation, AMirroredPosePosesTheMirrorImageOfTheBody) {
  // On a left-right symmetric skeleton (the mannequin's rest joints made exactly symmetric), each joint of the
  // mirrored pose sits where its twin sits in the original, reflected through x = 0. Negating x of the axis-angles
  // (a reflection taken for a rotation) or keeping each joint's own rotation puts the arms elsewhere.
  gp::SmplBody body(gp_test::mannequin());
  const auto& twins = gp::smplMirrorJoints();
  EXPECT_EQ(gp::smplJointNames()[twins[gp::smplJointIndex("left_elbow")]], "right_elbow");
  EXPECT_EQ(twins[gp::smplJointIndex("spine2")], gp::smplJointIndex("spine2"));
  const Eigen::Vector3d flip(-1.0, 1.0, 1.0);
  gp::Joints J = body.restJoints();
  for (int j = 0; j < gp::kNumJoints; ++j) {
    J.row(j) = 0.5 * (body.restJoints().row(j) + body.restJoints().row(twins[j]).cwiseProduct(flip.transpose()));
  }
  gp::Motion cmu = gp::openMotion(kCmu01, body, {gp_test::sourcePath("config/joint_maps/cmu.yaml"), {}});
  for (size_t f : {size_t(10), size_t(300), size_t(900)}) {
    const gp::SmplPose& pose = cmu.frames.at(f);
    const gp::SmplPose m = gp::mirroredPose(pose);
    const gp::Skeleton a = gp::poseSkeleton(J, gp::kSmplParents, pose);
    const gp::Skeleton b = gp::poseSkeleton(J, gp::kSmplParents, m);
    for (int j = 0; j < gp::kNumJoints; ++j) {
      EXPECT_LT((b.jointPosition(j) - a.jointPosition(twins[j]).cwiseProduct(flip)).norm(), 1e-12)
          << "frame " << f << ", " << gp::smplJointNames()[j];
    }
    EXPECT_EQ(gp::mirroredPose(m).pose_rad, pose.pose_rad);
    EXPECT_EQ(m.betas, pose.betas);
  }
  const gp::Motion back = gp::mirrored(gp::mirrored(cmu));
  EXPECT_EQ(back.frames.size(), cmu.frames.size());
  EXPECT_EQ(back.frames.back().trans_m, cmu.frames.back().trans_m);
}

TEST(MotionVariation, ARetimedMotionPlaysTheSourceAtItsSpeed) {
  // Frame k of the motion at speed s is the source at k * s / fps, to the source's end: twice as fast has half
  // the frames (slower playback, k / (s * fps), would have twice as many).
  gp::Motion m;
  m.fps = 10;
  m.frames.resize(21);
  for (size_t f = 0; f < m.frames.size(); ++f) {
    m.frames[f].pose_rad[3 * 18 + 1] = 0.05 * f;
    m.frames[f].trans_m.z() = 0.1 * f;
  }
  const gp::Motion fast = gp::retimed(m, 2.0);
  ASSERT_EQ(fast.frames.size(), 11u);
  EXPECT_EQ(fast.fps, m.fps);
  for (size_t k = 0; k < fast.frames.size(); ++k) EXPECT_EQ(fast.frames[k].pose_rad, m.frames[2 * k].pose_rad);
  const gp::Motion slow = gp::retimed(m, 0.5);
  ASSERT_EQ(slow.frames.size(), 41u);
  EXPECT_NEAR(slow.frames[3].pose_rad[3 * 18 + 1], 0.075, 1e-12);
  EXPECT_NEAR(slow.frames[3].trans_m.z(), 0.15, 1e-12);
  EXPECT_EQ(gp::retimed(m, 1.0).frames.size(), m.frames.size());
  for (double bad : {0.0, -1.0, 5.0, std::nan("")}) {
    try {
      gp::retimed(m, bad);
      ADD_FAILURE() << "speed " << bad << " was accepted";
    } catch (const gp::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("motion speed"), std::string::npos) << e.what();
    }
  }
}

TEST(PoseGate, RejectsWrongBodyOldStampsAndBadPosesWithoutForgettingTheLastGoodOne) {
  gp::PoseGateConfig config;
  config.body_id = "alice";
  gp::PoseGate gate(config);
  const gp::SmplPose good;
  EXPECT_EQ(gate.admit(good, "alice", 10.0), "");
  EXPECT_NE(gate.admit(good, "bob", 11.0).find("body_id 'bob'"), std::string::npos);
  EXPECT_NE(gate.admit(good, "alice", 9.0).find("before the previous"), std::string::npos);
  gp::SmplPose bad;
  bad.trans_m.x() = std::nan("");
  EXPECT_NE(gate.admit(bad, "alice", 12.0).find("trans[0]"), std::string::npos);
  // A rejected pose does not move the stamp on: 10.5 s is still after the last accepted 10 s.
  EXPECT_EQ(gate.admit(good, "alice", 10.5), "");
  EXPECT_EQ(gate.admit(good, "alice", 10.5), "") << "equal stamps are not going backwards";
  EXPECT_EQ(gate.accepted(), 3);
  EXPECT_EQ(gate.rejected(), 3);
}

TEST(PoseGate, ALoopedStreamRestartsAfterThreeOldStampsInARow) {
  gp::PoseGate gate;  // restart_after_backward = 3
  const gp::SmplPose good;
  EXPECT_EQ(gate.admit(good, "", 50.0), "");
  EXPECT_FALSE(gate.restarted());
  // One stale pose is rejected, and a forward pose clears the count.
  EXPECT_NE(gate.admit(good, "", 1.0), "");
  EXPECT_EQ(gate.admit(good, "", 50.1), "");
  EXPECT_FALSE(gate.restarted());
  // A bag played again from its start: the first two are rejected, the third starts the new stream.
  EXPECT_NE(gate.admit(good, "", 0.0), "");
  EXPECT_NE(gate.admit(good, "", 0.033), "");
  EXPECT_EQ(gate.admit(good, "", 0.066), "");
  EXPECT_TRUE(gate.restarted());
  EXPECT_EQ(gate.admit(good, "", 0.1), "");
  EXPECT_FALSE(gate.restarted());
  EXPECT_NE(gate.admit(good, "", 0.05), "") << "the new stream's stamps count from now on";
}

/// A pose whose left hip turns by `angle_rad` about x (interpolation is linear in it).
gp::SmplPose hipPose(double angle_rad) {
  gp::SmplPose p;
  p.pose_rad[3] = angle_rad;
  return p;
}

// Catches a live simulation driven to the newest pose (a step slower than the stream then plays the motion
// faster) and a playback that skips or repeats frames while it lags.
TEST(PosePlayback, StepsSlowerThanTheStreamPlayEveryFrameInOrderAndLag) {
  gp::PosePlaybackConfig config;  // 30 Hz
  config.max_lag_s = 5.0;
  gp::PosePlayback playback(config);
  const int64_t dt_ns = 33333333;  // the playback's frame, rounded to ns
  int pushed = 0;
  for (int step = 0; step < 20; ++step) {
    for (int k = 0; k < 3; ++k, ++pushed) playback.push(hipPose(0.01 * pushed), pushed * dt_ns);  // 3 frames a step
    const std::optional<gp::PlaybackPose> next = playback.next();
    ASSERT_TRUE(next.has_value());
    EXPECT_EQ(next->restart, step == 0);
    EXPECT_EQ(next->stamp_ns, step * dt_ns);
    EXPECT_NEAR(next->pose.pose_rad[3], 0.01 * step, 1e-9) << "step " << step;
  }
  EXPECT_NEAR(playback.lagS(), (pushed - 1 - 19) * 1e-9 * dt_ns, 1e-9);
  EXPECT_EQ(playback.fellBehind(), 0);
}

// Catches a playback that walks its own clock past a jittery stream at its rate: the meshes would then carry
// stamps of no pose, and the poses be blended rather than played.
TEST(PosePlayback, AJitteryStreamAtTheSimulationsRateIsPlayedPoseByPoseWithItsStamps) {
  gp::PosePlayback playback;  // 30 Hz
  for (int k = 0; k < 30; ++k) {
    // Seconds since 1970 with +-4 ms of jitter: a double would not hold the nanoseconds.
    const int64_t stamp_ns = 1766600000000000000LL + std::llround(1e9 * (k / 30.0 + 0.004 * std::sin(1.7 * k)));
    playback.push(hipPose(0.01 * k), stamp_ns);
    const gp::PlaybackPose next = *playback.next();
    EXPECT_EQ(next.stamp_ns, stamp_ns) << "pose " << k;
    EXPECT_EQ(next.pose.pose_rad[3], 0.01 * k) << "pose " << k;
  }
}

// Catches a playback that jumps to each new pose when poses come slower than the steps, and one that keeps
// stepping its clock past the newest pose (the next pose would then be played in a single step).
TEST(PosePlayback, ASparseStreamIsInterpolatedAndTheNewestPoseHeld) {
  gp::PosePlayback playback;  // 30 Hz steps, poses at 10 Hz
  playback.push(hipPose(0.0), 0);
  EXPECT_NEAR(playback.next()->pose.pose_rad[3], 0.0, 1e-12);
  EXPECT_NEAR(playback.next()->pose.pose_rad[3], 0.0, 1e-12) << "held: no newer pose";
  playback.push(hipPose(0.3), 100000000);
  EXPECT_NEAR(playback.next()->pose.pose_rad[3], 0.1, 1e-7);  // the frame is rounded to ns
  EXPECT_NEAR(playback.next()->pose.pose_rad[3], 0.2, 1e-7);
  const gp::PlaybackPose third = *playback.next();
  EXPECT_NEAR(third.pose.pose_rad[3], 0.3, 1e-9);
  EXPECT_EQ(third.stamp_ns, 100000000);
  EXPECT_FALSE(third.restart);
  EXPECT_EQ(playback.next()->stamp_ns, 100000000) << "the clock waits at the newest pose";
}

// Catches a lag that grows without bound, and a restart that does not say so (the garment would stay where it
// was while the body jumps).
TEST(PosePlayback, FallingTooFarBehindOrANewStreamRestartsAtTheNewestPose) {
  gp::PosePlaybackConfig config;
  config.max_lag_s = 0.5;
  gp::PosePlayback playback(config);
  playback.push(hipPose(0.0), 10000000000);
  EXPECT_TRUE(playback.next()->restart);
  for (int k = 1; k <= 20; ++k) playback.push(hipPose(0.01 * k), 10000000000 + 50000000LL * k);  // 1 s of poses, no step
  const gp::PlaybackPose caught_up = *playback.next();
  EXPECT_TRUE(caught_up.restart);
  EXPECT_EQ(caught_up.stamp_ns, 11000000000);
  EXPECT_NEAR(caught_up.pose.pose_rad[3], 0.2, 1e-12);
  EXPECT_EQ(playback.fellBehind(), 1);
  EXPECT_NEAR(playback.lagS(), 0.0, 1e-12);

  playback.push(hipPose(0.5), 3000000000);  // a stamp before the newest: a new stream
  const gp::PlaybackPose restarted = *playback.next();
  EXPECT_TRUE(restarted.restart);
  EXPECT_EQ(restarted.stamp_ns, 3000000000);
  playback.push(hipPose(0.6), 3100000000, /*new_stream=*/true);
  EXPECT_TRUE(playback.next()->restart);
  EXPECT_EQ(playback.fellBehind(), 1) << "only falling behind counts";
  gp::PosePlaybackConfig bad;
  bad.frame_dt_s = 0.0;
  EXPECT_THROW(gp::PosePlayback{bad}, gp::InputError);
}

TEST(Pose, ValidationNamesTheField) {
  gp::SmplPose p;
  EXPECT_EQ(gp::checkPose(p), "");
  p.pose_rad[3 * 18 + 1] = std::nan("");
  EXPECT_NE(gp::checkPose(p).find("left_elbow"), std::string::npos);
  p = gp::SmplPose();
  p.betas[2] = 50;
  EXPECT_NE(gp::checkPose(p).find("betas[2]"), std::string::npos);
  p = gp::SmplPose();
  p.trans_m.z() = std::numeric_limits<double>::infinity();
  EXPECT_NE(gp::checkPose(p).find("trans[2]"), std::string::npos);
  try {
    gp::makePose(std::vector<double>(10), std::vector<double>(71), std::vector<double>(3));
    FAIL();
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pose has 71 values, expected 72"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gp::makePose(std::vector<double>(9), std::vector<double>(72), std::vector<double>(3)), gp::InputError);
  EXPECT_NO_THROW(gp::makePose(std::vector<double>(10), std::vector<double>(72), std::vector<double>(3)));
}

}  // namespace
