#pragma once
// A physics sequence carried onto its multi-precision mesh, and its HDF5 file (written by gp multiprecision).
//
// The file is a sequence file (cloth_sequence.h: rest_vertices, faces, positions, poses, attributes) on the
// multi-precision mesh, so every reader of sequences reads it, plus:
//   mp_labels                     V_mp       int32    region per vertex: 0 low, 1 medium, 2 high
//   original_rest_vertices        V x 3      float64  the original rest mesh [m]
//   original_faces                F x 3      int32
//   original_degree               V          float64  deformation degree F_i (eq. 7) of the original vertices
//   mp_from_original_{row_start,index,weight}           V_mp rows over original vertices (mesh_transfer.h)
//   original_from_mp_{row_start,index,weight}           V rows over multi-precision vertices
//   attributes: t_low, t_high, samples, interval_frames, first_frame, coarsening_rate, source_sequence

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/multiprecision/deformation_degree.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"
#include "garment_prediction/core/multiprecision/multiprecision_mesh.h"

namespace gp {

struct MultiPrecisionSequence {
  ClothSequence sequence;            ///< on the multi-precision mesh
  std::vector<Region> labels;        ///< per multi-precision vertex
  TriangleMesh original;             ///< the original rest mesh
  Eigen::VectorXd original_degree;   ///< per original vertex
  RegionThresholds thresholds;
  DeformationConfig sampling;        ///< how the degree was sampled
  double coarsening_rate = 0.0;
  std::string source_sequence;       ///< the file it was made from
  MeshTransfer mp_from_original;
  MeshTransfer original_from_mp;
};

struct MultiPrecisionConfig {
  DeformationConfig sampling;                 ///< P, interval, first frame, smoothing
  std::optional<RegionThresholds> thresholds; ///< explicit t_low / t_high; if absent, from the fractions below
  double low_fraction = 0.5;                  ///< share of the original vertices labelled low
  double high_fraction = 0.15;                ///< share labelled high
  DivisionConfig division;
};

/// What the construction measured: region sizes both ways, time per step, and the division's representation error
/// (every frame carried to the multi-precision mesh and back, roundTripError).
struct MultiPrecisionReport {
  int low = 0, medium = 0, high = 0;  ///< original vertices per region
  double degree_ms = 0.0;
  DivisionTimings division;
  double total_ms = 0.0;              ///< degree + division
  double mean_error_m = 0.0;          ///< over all frames and original vertices
  double max_error_m = 0.0;
  int removed_vertices = 0, refined_faces = 0, transition_faces = 0;
  double original_min_angle_deg = 0.0, min_angle_deg = 0.0;  ///< sharpest face corner before and after
};

/// Builds the multi-precision mesh of `sequence` (eq. 7 degree over the sampled frames, thresholds, division) and
/// carries every frame onto it. Throws InputError on a bad config or sequence (see the parts).
MultiPrecisionSequence makeMultiPrecision(const ClothSequence& sequence, const MultiPrecisionConfig& config,
                                          MultiPrecisionReport* report = nullptr);

/// Writes atomically. Throws InputError if the parts do not match (label, degree and transfer sizes), FileError if
/// the file cannot be written.
void saveMultiPrecision(const MultiPrecisionSequence& mp, const std::string& path);

/// Reads and validates every shape and map (validateTransfer). Throws FileError naming the file and the dataset.
MultiPrecisionSequence loadMultiPrecision(const std::string& path);

}  // namespace gp
