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
  int from = -1;  ///< the first compared frame; -1: the first sequence's first motion frame
  int every = 5;
};

void compare(const CompareOptions& o) {
  if (o.every < 1) throw InputError("--every must be at least 1");
  const ClothSequence a = loadSequence(o.a), b = loadSequence(o.b);
  const int first = o.from >= 0 ? o.from : a.first_motion_frame;
  const SequenceDistance d = sequenceDistance(a, b, first);
  std::printf("%d frames from frame %d%s: mean %.2f mm, 99th percentile %.1f mm, worst frame's mean %.2f mm\n",
              d.frames, first, o.from >= 0 ? "" : " (the first motion frame)", d.mean_mm, d.p99_mm,
              d.worst_frame_mm);
  std::printf("per frame [mm]:");
  for (int k = 0; k < d.frames; k += o.every) std::printf(" %d:%.3g", first + k, d.frame_mean_mm[k]);
  std::printf("\n");
}

}  // namespace

Command addCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  auto* cmd = app.add_subcommand("compare", "How far two sequence files of one cloth are apart, per vertex: overall "
                                            "and every few frames");
  cmd->add_option("a", o->a, "sequence file (gp simulate --out)")->required();
  cmd->add_option("b", o->b, "sequence file of the same cloth")->required();
  cmd->add_option("--from", o->from, "first frame compared (default: a's first motion frame, after its pre-roll)");
  cmd->add_option("--every", o->every, "print every Nth frame's mean")->capture_default_str();
  return {cmd, [o] { compare(*o); }};
}

}  // namespace gp::cli
