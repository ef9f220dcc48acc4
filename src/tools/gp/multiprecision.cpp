// gp multiprecision: the low / medium / high division of a sequence's mesh, and the sequence carried onto it.

#include <cmath>
#include <cstdio>
#include <sstream>

#include "commands.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"

namespace gp::cli {
namespace {

struct MultiPrecisionOptions {
  std::string in, out, ply, table_csv;
  gp::MultiPrecisionConfig config;
  double t_low = NAN, t_high = NAN;
};

/// Region colours of the PLY: low blue, medium grey, high red.
Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> regionColors(const std::vector<gp::Region>& labels) {
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(labels.size(), 3);
  for (size_t i = 0; i < labels.size(); ++i) {
    switch (labels[i]) {
      case gp::Region::kLow: c.row(i) << 60, 110, 220; break;
      case gp::Region::kMedium: c.row(i) << 200, 200, 200; break;
      case gp::Region::kHigh: c.row(i) << 225, 60, 45; break;
    }
  }
  return c;
}

void multiprecision(MultiPrecisionOptions o) {
  if (std::isnan(o.t_low) != std::isnan(o.t_high)) throw gp::InputError("--t-low and --t-high go together");
  if (!std::isnan(o.t_low)) o.config.thresholds = gp::RegionThresholds{o.t_low, o.t_high};
  const gp::ClothSequence seq = gp::loadSequence(o.in);
  gp::MultiPrecisionReport r;
  gp::MultiPrecisionSequence mp = gp::makeMultiPrecision(seq, o.config, &r);
  mp.source_sequence = o.in;
  gp::saveMultiPrecision(mp, o.out);
  if (!o.ply.empty()) gp::savePly(mp.sequence.rest, regionColors(mp.labels), o.ply);
  const int n = static_cast<int>(seq.rest.V.rows()), n_mp = static_cast<int>(mp.sequence.rest.V.rows());
  const int P = o.config.sampling.samples;
  std::printf("%s: %s, %d vertices, %d faces, %zu frames; P = %d sampled frames\n", o.out.c_str(), seq.scene.c_str(), n,
              static_cast<int>(seq.rest.F.rows()), seq.frames.size(), P);
  std::printf("  thresholds t_low %.5f, t_high %.5f%s: low %d (%.1f %%), medium %d (%.1f %%), high %d (%.1f %%) vertices\n",
              mp.thresholds.t_low, mp.thresholds.t_high, o.config.thresholds ? " (given)" : " (from the fractions)", r.low,
              100.0 * r.low / n, r.medium, 100.0 * r.medium / n, r.high, 100.0 * r.high / n);
  std::printf("  multi-precision: %d vertices, %d faces (%d faces refined 1-to-4, %d transition faces, %d vertices "
              "removed by QEM)\n", n_mp, static_cast<int>(mp.sequence.rest.F.rows()), r.refined_faces, r.transition_faces,
              r.removed_vertices);
  std::printf("  sharpest face corner: %.1f deg (original %.1f deg)\n", r.min_angle_deg, r.original_min_angle_deg);
  std::printf("  time: degree %.0f ms, refine %.0f ms, coarsen %.0f ms, correspondence %.0f ms, total %.0f ms\n",
              r.degree_ms, r.division.refine_ms, r.division.coarsen_ms, r.division.correspondence_ms, r.total_ms);
  std::printf("  representation error (every frame to the multi-precision mesh and back): mean %.3f mm, max %.2f mm\n",
              1000.0 * r.mean_error_m, 1000.0 * r.max_error_m);
  if (!o.table_csv.empty()) {
    std::ostringstream row;
    row << seq.scene << ',' << seq.rest.F.rows() << ',' << n << ',' << seq.frames.size() << ',' << P << ','
        << mp.thresholds.t_low << ',' << mp.thresholds.t_high << ',' << r.low << ',' << r.medium << ',' << r.high << ','
        << mp.sequence.rest.F.rows() << ',' << n_mp << ',' << r.degree_ms << ',' << r.division.refine_ms << ','
        << r.division.coarsen_ms << ',' << r.division.correspondence_ms << ',' << r.total_ms << ','
        << 1000.0 * r.mean_error_m << ',' << 1000.0 * r.max_error_m << ',' << r.original_min_angle_deg << ','
        << r.min_angle_deg;
    gp::appendCsvRow(o.table_csv,
                     "scene,faces,vertices,frames,samples,t_low,t_high,low,medium,high,mp_faces,mp_vertices,degree_ms,"
                     "refine_ms,coarsen_ms,correspondence_ms,total_ms,mean_error_mm,max_error_mm,original_min_angle_deg,"
                     "min_angle_deg",
                     row.str());
  }
}

}  // namespace

Command addMultiprecision(CLI::App& app) {
  auto o = std::make_shared<MultiPrecisionOptions>();
  auto* cmd = app.add_subcommand("multiprecision", "Divide a sequence's mesh into low / medium / high deformation regions, coarsen and "
                                    "refine them, and carry the sequence onto the result (HDF5)");
  cmd->add_option("--in", o->in, "sequence .h5 (gp simulate)")->required();
  cmd->add_option("--out", o->out, "output .h5")->required();
  cmd->add_option("--samples", o->config.sampling.samples, "P, sampled frames")->capture_default_str();
  cmd->add_option("--interval", o->config.sampling.interval_frames, "frames between samples (0: spread over the sequence)")
      ->capture_default_str();
  cmd->add_option("--first-frame", o->config.sampling.first_frame, "first sampled frame")->capture_default_str();
  cmd->add_option("--smoothing", o->config.sampling.smoothing_iterations, "1-ring smoothing passes of the degree")
      ->capture_default_str();
  cmd->add_option("--t-low", o->t_low, "explicit low threshold (with --t-high; else from the fractions)");
  cmd->add_option("--t-high", o->t_high, "explicit high threshold");
  cmd->add_option("--low-fraction", o->config.low_fraction, "share of vertices labelled low")->capture_default_str();
  cmd->add_option("--high-fraction", o->config.high_fraction, "share of vertices labelled high")->capture_default_str();
  cmd->add_option("--coarsening-rate", o->config.division.coarsening_rate, "share of the low region's vertices kept")
      ->capture_default_str();
  cmd->add_option("--min-high-corners", o->config.division.min_high_corners, "high corners that make a face refined")
      ->capture_default_str();
  cmd->add_option("--max-edge-ratio", o->config.division.max_edge_ratio,
                     "longest coarsened edge over the mean edge (0: unbounded)")->capture_default_str();
  cmd->add_option("--min-angle", o->config.division.min_angle_deg, "sharpest corner of a coarsened face [deg]")
      ->capture_default_str();
  cmd->add_flag("--smooth-original-vertices", o->config.division.smooth_original_vertices,
                   "apply Loop's vertex mask inside the refined region");
  cmd->add_option("--ply", o->ply, "also write the multi-precision rest mesh coloured by region (PLY)");
  cmd->add_option("--table-csv", o->table_csv, "append the figures as a CSV row (docs table)");
  return {cmd, [o] { multiprecision(*o); }};
}

}  // namespace gp::cli
