#pragma once
// Super-resolution datasets for free cloth (paper sec. 3.4, 4.2.2): paired coarse and fine simulations of a grid
// scene (flag, cloth_ball, ball_through_cloth) under the same forcing, many of them with different seeds, split by
// sequence into training and validation.
//
// How the pairs are kept close enough to learn from: a flag in gusty wind is chaotic, and two free runs at
// different resolutions part by tens of centimetres within seconds (docs/bench/sim.csv: 61 mm mean for the 32 x 32
// truth against a finer one), more than any network can recover from a coarse input. So the coarse run is the
// real-time simulation, left free (the network is trained and tested on what it will see), and the fine run
// tracks it (Kavan et al. 2011): every coarse vertex has a tracking window of fine vertices (tent weights one
// coarse spacing wide) whose weighted average is held where the same window of the coarse surface is, so the
// fine cloth keeps the coarse run's large-scale motion and adds the folds that only its resolution can form.
// Both runs share the scene file, the seed's forcing (wind, ball), the pins and the material; the coarse run uses
// the real-time quality (coarse_substeps), the fine run the ground-truth quality (fine_substeps). Validation
// sequences also get a free fine run, to report how far the tracked truth is from an untracked one.
//
// A dataset directory holds
//   plan.yaml                        the sequences (name, seed, split) and the settings below
//   <name>_coarse.h5, <name>_fine.h5 the pair (cloth_sequence.h), per plan entry
//   <name>_fine_free.h5              validation entries only: the untracked fine run

#include <functional>
#include <string>
#include <vector>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_sequence.h"

namespace gp {

struct SrDatasetConfig {
  int coarse_grid = 32;        ///< coarse N x N vertices (the network's input image side)
  int fine_grid = 128;         ///< fine N x N vertices (the output image side); (fine - 1) / (coarse - 1) ~ 4
  int coarse_substeps = 5;     ///< the real-time coarse simulation's quality
  int fine_substeps = 20;      ///< the ground truth's quality
  int frames = 150;            ///< frames per sequence (30 Hz)
  int sequences = 20;          ///< plan entries
  int validation = 4;          ///< of them held out (the last ones)
  unsigned first_seed = 100;   ///< seeds first_seed, first_seed + 1, ...
};

struct SrSequenceSpec {
  std::string name;
  unsigned seed = 0;
  bool validation = false;
};

std::vector<SrSequenceSpec> defaultSrPlan(const SrDatasetConfig& config);
/// plan.yaml's text and its reader (the settings and the entries). Throws FileError naming a missing key.
std::string srPlanYaml(const SrDatasetConfig& config, const std::vector<SrSequenceSpec>& plan);
void loadSrPlan(const std::string& path, SrDatasetConfig& config, std::vector<SrSequenceSpec>& plan);

/// The scene of one plan entry at grid side `grid`: the base scene with the seed's forcing. Flag: gust phases,
/// mean wind 4-8 m/s turned up to 25 degrees about the vertical, lift 0-1.5 m/s, gust amplitude 2-4 m/s.
/// cloth_ball: ball radius 0.22-0.35 m resting on the floor, offset up to 0.15 m, drop height 0.7-1.0 m.
/// ball_through_cloth: ball height and speed. Throws InputError for a garment scene.
SceneConfig srSceneForSequence(const SceneConfig& base, const SrSequenceSpec& spec, int grid, int substeps);

/// Tracking windows on a fine grid scene for a coarse grid of the same sheet, and the linear map from the coarse
/// positions to their targets: target_k = sum_j weight_kj * coarse(uv of fine vertex j), the same window applied
/// to the coarse surface, so a fine sheet lying on the coarse surface meets every target exactly.
struct SrTracking {
  std::vector<ClothSolver::TrackingWindow> windows;   ///< one per coarse vertex
  /// Per window, the coarse vertices and weights that give its target (sparse rows).
  std::vector<std::vector<std::pair<int, double>>> target_rows;
  /// targets (#windows x 3) from coarse positions (coarse_grid^2 x 3).
  MatrixX3dR targets(const MatrixX3dR& coarse) const;
};
SrTracking makeSrTracking(int coarse_grid, int fine_grid);

struct SrPair {
  ClothSequence coarse, fine;
  ClothSequence fine_free;  ///< empty frames unless simulated
};

/// Simulates one entry: the coarse run, then the fine run tracking it (and the free fine run if `free_fine`).
/// on_frame(done, total) for a progress line. Throws InputError naming the run and frame if one blows up.
SrPair simulateSrPair(const SceneConfig& base, const SrSequenceSpec& spec, const SrDatasetConfig& config, bool free_fine,
                      const std::function<void(int, int)>& on_frame = {});

}  // namespace gp
