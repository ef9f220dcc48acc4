// gp retarget: a BVH onto SMPL, with the tracking error of the retargeting.

#include <cstdio>

#include "commands.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/util/error.h"

namespace gp::cli {
namespace {

void retarget(const std::string& bvh, const std::string& map, const std::string& body_path) {
  const auto body = openBody(body_path);
  gp::MotionSourceConfig config;
  config.joint_map_path = map;
  gp::RetargetReport r;
  const gp::Motion m = gp::openMotion(bvh, *body, config, &r);
  int bad = 0;
  for (const gp::SmplPose& p : m.frames) bad += gp::checkPose(p).empty() ? 0 : 1;
  std::printf("%s: %zu frames at %.3f Hz (%.1f s), %d invalid poses\n", bvh.c_str(), m.frames.size(), m.fps,
              m.durationS(), bad);
  std::printf("dropped %d leading frame(s): the first frame jumps into the second at %.0f rad/s\n",
              r.dropped_start_frames, r.start_jump_rad_s);
  std::printf("scale %.5f m/unit, BVH rest pose is %.1f deg from the T-pose at most\n", r.scale_m_per_unit,
              r.max_rest_alignment_deg);
  const auto& names = gp::smplJointNames();
  std::printf("bone direction error over the %zu bones both skeletons have: mean %.2e deg, max %.2e deg\n",
              r.bones.size(), r.mean_bone_direction_error_deg, r.max_bone_direction_error_deg);
  std::string filled, shared;
  for (const int j : r.left_out) filled += " " + names[j];
  for (const int j : r.shared) shared += " " + names[j];
  std::printf("left out (follow their parent):%s\n", filled.empty() ? " none" : filled.c_str());
  std::printf("shared (rotation split along the chain):%s\n", shared.empty() ? " none" : shared.c_str());
  std::printf("joint position error (bone lengths differ): mean %.1f mm, max %.1f mm\n",
              1000.0 * r.mean_joint_position_error_m, 1000.0 * r.max_joint_position_error_m);
  if (bad > 0) throw gp::InputError("retargeting produced invalid poses");
}

}  // namespace

Command addRetarget(CLI::App& app) {
  struct Options {
    std::string bvh = defaultBvh(), map = defaultJointMap(), body = defaultBody();
  };
  auto o = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("retarget", "Retarget a BVH onto SMPL and report the tracking error");
  cmd->add_option("--bvh", o->bvh, "BVH file")->capture_default_str();
  cmd->add_option("--map", o->map, "YAML joint map")->capture_default_str();
  cmd->add_option("--body", o->body, "body model .h5")->capture_default_str();
  return {cmd, [o] { retarget(o->bvh, o->map, o->body); }};
}

}  // namespace gp::cli
