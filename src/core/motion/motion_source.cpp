#include "garment_prediction/core/motion/motion_source.h"

#include "garment_prediction/core/motion/bvh_clip.h"

namespace gp {

Motion openMotion(const std::string& spec, const SmplBody& body, const MotionSourceConfig& config,
                  RetargetReport* report) {
  const std::string prefix = "procedural:";
  if (spec.rfind(prefix, 0) == 0) {
    ProceduralConfig pc = config.procedural;
    pc.kind = parseProceduralKind(spec.substr(prefix.size()));
    // Stand on the floor y = 0 (as retargeted BVH clips do): lift the root by the depth of the feet.
    pc.pelvis_height_m = -body.restVertices().col(1).minCoeff();
    Motion m = makeProceduralMotion(pc);
    for (SmplPose& p : m.frames) p.betas = body.betas();
    return m;
  }
  const BvhClip clip = loadBvh(spec);
  Motion m = retargetBvh(clip, loadJointMap(config.joint_map_path), body, report);
  const double jump = jointSpeedRadS(m, 0);
  const int dropped = dropDiscontinuousStart(m);
  if (report) {
    report->dropped_start_frames = dropped;
    report->start_jump_rad_s = jump;
  }
  m.name = spec;
  return m;
}

}  // namespace gp
