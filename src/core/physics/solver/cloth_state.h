#pragma once
// Internal to ClothSolver (cloth_solver.h): the state its driver owns and passes to the method of each substep —
// the positions, masses, constraints, pins, tracking windows and colliders — and what the methods report back.

#include <array>
#include <chrono>
#include <memory>
#include <vector>

#include "garment_prediction/core/physics/cloth_solver.h"

namespace gp {

/// A stretch constraint: an edge of the rest mesh and its rest length [m].
struct ClothEdge {
  int a, b;
  double rest;
};

/// An isometric bending stencil (Bergou et al. 2006) on an interior edge: the edge's two vertices, then the two
/// opposite ones; the cotangent weights K of the rest shape (the curvature vector is sum_i K_i x_i), the rest
/// curvature's magnitude, and XPBD's compliance 3 / (A k_bend).
struct ClothBend {
  std::array<int, 4> v;
  std::array<double, 4> K;
  double rest_curvature;
  double compliance;
};

/// Every vertex index and row here is in the solver's numbering (ClothSolver's to_outer_ names them for the caller).
struct ClothState {
  ClothMaterial material;
  SolverConfig config;  ///< as constructed, with setQuality's substeps and iterations
  int threads = 1;      ///< for this step (config.threads, or 1 when AdaptiveThreads found that faster)

  MatrixX3iR F;  ///< the rest mesh's faces, renumbered
  MatrixX3dR X;  ///< positions at the substep's start (#V x 3) [m]
  /// The substep's positions: in, the inertial prediction X + h v with the pinned vertices at their targets; out,
  /// where the method leaves them (#V x 3) [m].
  MatrixX3dR P;
  Eigen::VectorXd mass;      ///< lumped, a third of each incident triangle [kg]
  Eigen::VectorXd inv_mass;  ///< 0 for pinned vertices [1/kg]

  /// Ordered from where the cloth is held outwards, in two halves: [edge_part_begin[p], edge_part_begin[p + 1])
  /// is half p's (p = 0, 1), then those spanning both up to edge_part_begin[3] (the same for the bends).
  std::vector<ClothEdge> edges;
  std::vector<ClothBend> bends;
  std::array<int, 4> edge_part_begin{}, bend_part_begin{};
  std::vector<int> pinned;

  std::vector<ClothSolver::TrackingWindow> tracking;  ///< weights normalised to sum to 1
  MatrixX3dR track_from, track_to;                    ///< targets at the frame's start and end (#windows x 3) [m]

  std::vector<PlaneCollider> planes;
  std::vector<SphereCollider> spheres;  ///< centres at the frame's start
  std::shared_ptr<BodyCollider> body;   ///< posed at the substep's end; may be null

  /// What the methods report for the statistics (StepStats): the largest vertex move in the last iteration of the
  /// last substep [m] (0 for XPBD), and the vertices pushed out after a solve they were not in contact for,
  /// summed over the step (the driver zeroes it at the step's start).
  double residual_m = 0.0;
  int late_contacts = 0;
  /// VBD with self_collision: the last substep's self-contact pairs, those pressed at its end, and the pairs found
  /// crossed at a substep's start, summed over the step (the driver zeroes it).
  int self_pairs = 0, self_pressed = 0, self_crossed = 0;
  StepTimes times;  ///< summed over the step's substeps (the driver zeroes it)
};

/// Adds the milliseconds since the last lap (or construction) to a part's sum at each lap.
class PartClock {
 public:
  PartClock() : last_(std::chrono::steady_clock::now()) {}
  void lap(double& part_ms) {
    const auto now = std::chrono::steady_clock::now();
    part_ms += std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_;
};

/// The tracking windows as hard linear constraints on P, targets interpolated to u in [0, 1] over the frame: one
/// Gauss-Seidel pass, pinned vertices staying (Kavan et al. 2011; cloth_solver.h).
void solveTracking(ClothState& state, double u);

}  // namespace gp
