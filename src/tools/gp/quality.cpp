// gp quality: a sequence file judged as a truth (cloth_quality.h), frame by frame: its worst frames and a summary.

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "garment_prediction/core/physics/cloth_quality.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/error.h"

namespace gp::cli {

namespace {

struct QualityOptions {
  std::string run;
  int from = -1;                     ///< first frame judged; -1: the file's first motion frame
  int self_intersections_every = 0;  ///< count CGAL's self-intersecting pairs every N frames (0: never)
  int top = 8;
};

void quality(const QualityOptions& o) {
  if (o.top < 1 || o.self_intersections_every < 0) {
    throw InputError("--top must be positive, --self-intersections-every not negative");
  }
  const ClothSequence seq = loadSequence(o.run);
  const int first = o.from >= 0 ? o.from : seq.first_motion_frame;
  const int frames = static_cast<int>(seq.frames.size());
  if (first >= frames) throw InputError(o.run + ": no frame from frame " + std::to_string(first));
  const ClothQualityMeter meter(seq.rest);
  std::vector<std::pair<ClothQuality, int>> judged;
  int torn = 0;
  double worst_p99 = 0.0;
  long worst_pairs = -1;
  for (int t = first; t < frames; ++t) {
    const bool count = o.self_intersections_every > 0 && (t - first) % o.self_intersections_every == 0;
    const ClothQuality q = meter.measure(seq.frames[t].cast<double>(), count);
    torn += q.edges_over_2 > 0 ? 1 : 0;
    worst_p99 = std::max(worst_p99, q.p99_strain);
    worst_pairs = std::max(worst_pairs, q.self_intersections);
    judged.push_back({q, t});
  }
  std::sort(judged.begin(), judged.end(), [](const auto& a, const auto& b) {
    return a.first.max_strain != b.first.max_strain ? a.first.max_strain > b.first.max_strain : a.second < b.second;
  });
  for (int k = 0; k < std::min<int>(o.top, judged.size()); ++k) {
    const auto& [q, t] = judged[k];
    const std::string pairs =
        q.self_intersections >= 0 ? ", " + std::to_string(q.self_intersections) + " self-intersecting face pairs" : "";
    std::printf("frame %d: worst edge %.0f %%, %d edges over 2x and %d over 1.5x their rest length, p99 strain "
                "%.1f %%%s\n", t, 100.0 * q.max_strain, q.edges_over_2, q.edges_over_1_5, 100.0 * q.p99_strain,
                pairs.c_str());
  }
  std::printf("%d frames from frame %d: %d with an edge over 2x, worst p99 strain %.1f %%", frames - first, first, torn,
              100.0 * worst_p99);
  if (worst_pairs >= 0) {
    std::printf(", at most %ld self-intersecting face pairs (every %d frames)", worst_pairs,
                o.self_intersections_every);
  }
  std::printf("\n");
}

}  // namespace

Command addQuality(CLI::App& app) {
  auto o = std::make_shared<QualityOptions>();
  auto* cmd = app.add_subcommand("quality", "A sequence file judged as a truth: its most strained frames (edges over "
                                            "1.5x and 2x, p99 strain, self-intersecting pairs) and a summary");
  cmd->add_option("run", o->run, "sequence file (gp simulate --out, a dataset's)")->required();
  cmd->add_option("--from", o->from, "first frame judged (default: the file's first motion frame)");
  cmd->add_option("--self-intersections-every", o->self_intersections_every,
                  "count self-intersecting face pairs (CGAL) every N frames (0: never)")->capture_default_str();
  cmd->add_option("--top", o->top, "how many of the most strained frames to list")->capture_default_str();
  return {cmd, [o] { quality(*o); }};
}

}  // namespace gp::cli
