// gp compare: how far two runs of one cloth are apart (sequence_distance.h), overall and frame by frame.

#include <cstdio>
#include <string>

#include "commands.h"
#include "garment_prediction/core/physics/sequence_distance.h"
#include "garment_prediction/core/util/error.h"

namespace gp::cli {

namespace {

struct CompareOptions {
  std::string a, b;
  int from = -1;    ///< a's first compared frame; -1: a's first motion frame
  int b_from = -1;  ///< b's frame compared with a's first; -1: the same number (or found by the pose)
  int frames = -1;  ///< -1: as many as both have
  int every = 5;
  bool align_poses = false, pelvis_frame = false;
};

void compare(const CompareOptions& o) {
  if (o.every < 1) throw InputError("--every must be at least 1");
  if (o.align_poses && o.b_from >= 0) throw InputError("--align-poses and --b-from: one way to find b's frame");
  const ClothSequence a = loadSequence(o.a), b = loadSequence(o.b);
  SequenceAlignment align;
  align.a_first = o.from >= 0 ? o.from : a.first_motion_frame;
  align.b_first = o.b_from;
  align.frames = o.frames;
  align.in_pelvis_frame = o.pelvis_frame;
  if (align.a_first >= static_cast<int>(a.frames.size())) {
    throw InputError(o.a + " has " + std::to_string(a.frames.size()) + " frames: none from frame " +
                     std::to_string(align.a_first));
  }
  if (o.align_poses) {
    if (a.poses.empty()) throw InputError(o.a + " has no poses to align by");
    double gap = 0.0;
    align.b_first = frameShowingPose(b, a.poses[align.a_first], &gap);
    std::printf("frame %d of a shows the pose of b's frame %d (largest joint angle difference %.2e rad)\n",
                align.a_first, align.b_first, gap);
  }
  const SequenceDistance d = sequenceDistance(a, b, align);
  std::printf("%d frames from frame %d of a%s and %d of b%s: mean %.2f mm, 99th percentile %.1f mm, worst frame's "
              "mean %.2f mm\n", d.frames, align.a_first, o.from >= 0 ? "" : " (its first motion frame)",
              align.b_first >= 0 ? align.b_first : align.a_first, o.pelvis_frame ? ", in the pelvis frame" : "",
              d.mean_mm, d.p99_mm, d.worst_frame_mm);
  std::printf("per frame of a [mm]:");
  for (int k = 0; k < d.frames; k += o.every) std::printf(" %d:%.3g", align.a_first + k, d.frame_mean_mm[k]);
  std::printf("\n");
}

}  // namespace

Command addCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = app.add_subcommand("compare", "How far two sequence files of one cloth are apart, per vertex: overall "
                                            "and every few frames");
  cmd->add_option("a", o->a, "sequence file (gp simulate --out)")->required();
  cmd->add_option("b", o->b, "sequence file of the same cloth")->required();
  cmd->add_option("--from", o->from, "a's first frame compared (default: its first motion frame, after its pre-roll)");
  cmd->add_option("--b-from", o->b_from, "b's frame compared with a's first (default: the same frame number)");
  cmd->add_flag("--align-poses", o->align_poses,
                "b's frame compared with a's first is the one showing its body pose (the same motion from another "
                "start: a clip cut, a longer ramp)");
  cmd->add_option("--frames", o->frames, "frames compared (default: as many as both runs have)");
  cmd->add_flag("--pelvis-frame", o->pelvis_frame,
                "vertices in each frame's pelvis frame (the body's placement in the world left out)");
  cmd->add_option("--every", o->every, "print every Nth frame's mean (numbered as a's frames)")
      ->capture_default_str();
  return {cmd, [o] { compare(*o); }};
}

}  // namespace gp::cli
