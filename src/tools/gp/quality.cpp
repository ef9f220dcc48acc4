// gp quality: a sequence file judged as a truth (cloth_quality.h), frame by frame: its worst frames and a summary.

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/garment/garment_openings.h"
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
  std::string openings_body;  ///< a body model: follow the garment's openings along its bones ("": not)
};

/// Each opening's rise along its bone (garment_openings.h) at the first motion frame and over the motion.
void reportOpenings(const ClothSequence& seq, const std::string& body_path, int first) {
  const int frames = static_cast<int>(seq.frames.size());
  if (seq.poses.size() != seq.frames.size()) throw InputError("--openings: the sequence has no poses");
  SmplBody body(std::make_shared<const BodyModel>(loadBodyModel(body_path)));
  body.setShape(seq.poses.front().betas);
  SmplPose rest = seq.poses.front();  // the rest garment's pose: the first pose's root placement, limbs at rest
  rest.pose_rad.tail(kPoseDim - 3).setZero();
  const std::vector<GarmentOpening> openings = findGarmentOpenings(seq.rest.V, seq.rest.F, body.skeleton(rest));
  std::vector<double> at_first_m(openings.size()), mean_m(openings.size(), 0.0), most_m(openings.size(), -1e9);
  std::vector<int> most_frame(openings.size(), first);
  for (int t = first; t < frames; ++t) {
    const Skeleton posed = body.skeleton(seq.poses[t]);
    const MatrixX3dR X = seq.frames[t].cast<double>();
    for (size_t k = 0; k < openings.size(); ++k) {
      const double rise_m = openingRiseM(openings[k], X, posed);
      if (t == first) at_first_m[k] = rise_m;
      mean_m[k] += rise_m / (frames - first);
      if (rise_m > most_m[k]) most_m[k] = rise_m, most_frame[k] = t;
    }
  }
  const auto& names = smplJointNames();
  for (size_t k = 0; k < openings.size(); ++k) {
    std::printf("opening on %s -> %s (%zu vertices): %+.1f cm along it toward %s at frame %d, %+.1f mean from there, "
                "%+.1f at most (frame %d)\n", names[openings[k].chain[1]].c_str(), names[openings[k].chain[2]].c_str(),
                openings[k].vertices.size(), 100.0 * at_first_m[k], names[openings[k].chain[0]].c_str(), first,
                100.0 * mean_m[k], 100.0 * most_m[k], most_frame[k]);
  }
}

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
  if (!o.openings_body.empty()) reportOpenings(seq, o.openings_body, first);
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
  cmd->add_option("--openings", o->openings_body,
                  "a body model (models/mannequin.h5): how far each opening (cuff, hem, collar) has moved along the "
                  "bone it sits on since rest, by the sequence's poses");
  cmd->add_option("--top", o->top, "how many of the most strained frames to list")->capture_default_str();
  return {cmd, [o] { quality(*o); }};
}

}  // namespace gp::cli
