#pragma once
// The cloth solver: XPBD with small steps (Macklin et al., "Small Steps in Physics Simulation", 2019).
// Each frame is split into `substeps`; every substep integrates external forces, sweeps the stretch constraints
// `stretch_iterations` times (lambda accumulated over the sweeps, restarting at zero each substep), every other
// sweep followed by the collision projection so that support from the body travels through the next sweep, then
// the bending constraints and the collisions once more. The quality knobs are the substep and sweep counts.
//
// Constraints: edge stretch (distance, compliance from the material; shear comes from the triangle edges) and
// isometric bending (Bergou et al. 2006): for each interior edge, the curvature vector c = sum_i K_i x_i of its
// four vertices, with K_i the cotangent weights of the rest shape; the constraint C = |c| - |c_rest| with
// compliance 3 / (A k_bend) keeps the rest curvature's magnitude (exact for flat rest shapes, the standard
// isometric model; for curved rest shapes, a rotation-invariant reading of it).
// Forces: gravity, per-triangle aerodynamic drag and lift against the wind, velocity damping.
// Collisions: planes, spheres and the body, keeping the material's thickness, with Coulomb friction relative
// to the collider's own motion.
// Pins: pinned vertices are kinematic; their targets are set per frame (a flag pole, a waistband on the body)
// and interpolated over the substeps. Long-range attachments (Kim et al. 2012): before every stretch sweep each
// free vertex is pulled back to within its rest path length of its nearest pin, a limit that is exact for
// inextensible cloth and carries the pins' support across the whole sheet at once (one sweep alone moves it an
// edge or so). Two threads: the mesh is split in two halves across the direction support
// flows in; each half's constraints run in their own thread, those spanning both after them, and per-vertex work
// is shared. Deterministic: the split and every order depend only on the rest mesh and pins, so the result is
// bit-identical for any thread count. No allocation in step().
// Tracking (Kavan et al., "Physics-inspired upsampling for cloth simulation in games", 2011): optional linear
// constraints sum_k w_k x_k = target, each a low-pass window of vertices asked to sit where a coarse simulation
// puts the same window; with them a fine run keeps a coarse run's large-scale motion and adds its own folds
// (the super-resolution datasets, sr_dataset.h). Hard (zero compliance), one Gauss-Seidel sweep per substep after
// the stretch sweeps, targets interpolated over the substeps like the pins.
//
// The other methods (projective dynamics, Vertex Block Descent, Newton's method) solve the same substep as an
// implicit-Euler minimisation; each is described with its settings in solver_config.h. The solver is a driver: it
// keeps the mesh, the constraints, the pins, the colliders and the statistics, integrates the forces, and hands
// each substep to the configured method (src/core/physics/solver/).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "garment_prediction/core/util/adaptive_threads.h"
#include "garment_prediction/core/physics/cloth_material.h"
#include "garment_prediction/core/physics/colliders.h"
#include "garment_prediction/core/physics/solver_config.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Where a step's time went [ms], each part summed over its substeps. The other methods than VBD fill contact_ms
/// with the driver's share only (the body's pose and candidate parts). What is left of the step's time is the
/// driver's (forces, pins, velocities) and, for those methods, their substeps'.
struct StepTimes {
  /// The body: its pose and candidate parts; VBD's contact planes, tracking windows and push-out after the solve
  double contact_ms = 0.0;
  double self_ms = 0.0;     ///< VBD's self-contact search and the colouring redone with its pairs
  /// VBD's sweeps, the curvatures they start from, the acceleration's energy checks and the pairs' statistics
  double sweeps_ms = 0.0;
  double coarse_ms = 0.0;   ///< VBD's coarse level: its matrix, factorisation and corrections
  double step_ms = 0.0;     ///< the whole step
};

/// What the last step did (for tests and diagnostics).
struct StepStats {
  double max_stretch = 0.0;        ///< max over edges of |len / rest - 1| after the step
  double mean_stretch = 0.0;       ///< mean over edges of |len / rest - 1|
  double p99_stretch = 0.0;        ///< 99th percentile over edges of |len / rest - 1|
  double max_penetration_m = 0.0;  ///< deepest vertex inside a collider surface (before thickness), pinched excluded
  int num_inside = 0;              ///< vertices inside a collider surface after the step, pinched excluded
  int num_pinched = 0;             ///< vertices caught between two touching body parts (BodyContact::pinched)
  /// VBD and Newton with hold_pinched (VbdConfig, NewtonConfig): vertices the solver held in at least one substep
  /// of the step (it holds by the pinch at each substep's start, so a vertex can be held and no longer pinched at
  /// the step's end).
  int num_held = 0;
  /// Issue 11's contact targets: vertices more than 2 mm inside a collider (pinched excluded), and the largest
  /// |len / rest - 1| over edges with neither end in a held region (pinched at the step's end or held in one of
  /// its substeps).
  int num_deep = 0;
  double max_stretch_unheld = 0.0;
  /// Of num_deep, the vertices the solver moves: neither held in any substep of the step (num_held's: the
  /// target's "apart from held") nor pinned (a waistband following the skinned body can be inside its parts, where
  /// no solver moves it).
  int num_deep_unheld = 0;
  /// Projective, VBD and Newton: the largest vertex move in the last iteration of the last substep [m] (how far
  /// from converged), and vertices pushed out after a solve they were not in contact for, over the step. 0 for XPBD.
  double residual_m = 0.0;
  int num_late_contacts = 0;
  /// VBD with self_collision (VbdConfig): the last substep's self-contact pairs (within self_query_m at its start)
  /// and of them those pressed at its end (the layers closer than self_thickness_m). 0 otherwise.
  int num_self_pairs = 0;
  int num_self_pressed = 0;
  /// Pairs found crossed at a substep's start (their side kept from the substep before), summed over the step.
  int num_self_crossed = 0;
  StepTimes times;
};

struct ClothState;
class SubstepMethod;

class ClothSolver {
 public:
  /// Rest mesh (positions = initial state, SMPL-like y-up frame [m]). Throws InputError on a bad mesh or config.
  ClothSolver(const TriangleMesh& rest, const ClothMaterial& material, const SolverConfig& config);
  ~ClothSolver();
  ClothSolver(const ClothSolver&) = delete;
  ClothSolver& operator=(const ClothSolver&) = delete;

  /// Makes vertices kinematic; their targets start at their current positions.
  void setPinned(const std::vector<int>& vertices);
  /// Targets of the pinned vertices at the end of the next step (#pinned x 3, in setPinned's order).
  void setPinTargets(const MatrixX3dR& targets);
  const std::vector<int>& pinned() const;

  /// One tracking window: vertices and weights (normalized to sum to 1 when set).
  struct TrackingWindow {
    std::vector<int> vertices;
    std::vector<double> weights;
  };
  /// Replaces the tracking windows; their targets start where the windows are now. Throws InputError on an
  /// out-of-range vertex, a negative or non-finite weight, or a window whose weights sum to zero.
  void setTracking(std::vector<TrackingWindow> windows);
  /// Targets of the tracking windows at the end of the next step (#windows x 3, in setTracking's order) [m].
  void setTrackingTargets(const MatrixX3dR& targets);
  /// Each window's weighted average of the current positions (#windows x 3) [m].
  MatrixX3dR trackedAverages() const;

  void setWind(const Eigen::Vector3d& wind_m_s) { wind_ = wind_m_s; }
  void setPlanes(std::vector<PlaneCollider> planes);
  void setSpheres(std::vector<SphereCollider> spheres);
  /// The body's skinning transforms at fraction u in [0, 1] of the next step.
  using BodyPoseAt = std::function<std::array<Eigen::Isometry3d, kNumJoints>(double u)>;
  /// The body collider and its motion over each step.
  void setBody(std::shared_ptr<BodyCollider> body, BodyPoseAt pose_at);

  /// Advances one frame (config.frame_dt_s).
  void step();
  /// Runs the next steps at `substeps` x `stretch_iterations`, keeping the state (positions, velocities, the last
  /// substep's contact forces): a run continued at another quality from a common state measures the step's and the
  /// sweeps' error apart from the path that led there (gp simulate --refine-from). Throws InputError on a bad count.
  void setQuality(int substeps, int stretch_iterations);
  /// Puts the cloth at X (#V x 3) at rest (zero velocity); pinned vertices and their targets move there too.
  void reset(const MatrixX3dR& X);

  /// The vertices in the rest mesh's order (the solver numbers them its own way inside).
  const MatrixX3dR& positions() const;
  const MatrixX3dR& velocities() const { return Vel_out_; }
  const MatrixX3iR& faces() const { return F_; }
  /// Figures of the last step, computed on the first call after it (a body query per vertex and a partial sort
  /// over the edges: work a real-time loop that never reads them should not pay). Not to be called concurrently
  /// with step().
  const StepStats& lastStats() const;
  /// Kinetic + gravitational potential energy [J]. (XPBD's unconverged constraint residuals make an elastic
  /// energy 0.5 C^2 / alpha meaningless, so it is left out.)
  double mechanicalEnergy() const;
  /// Kinetic energy alone [J] (a statistic of chaotic scenes that should not depend on the step).
  double kineticEnergy() const;
  const SolverConfig& config() const;
  /// Threads the last step ran on (config.threads, or 1 when adapt_threads found that faster).
  int threadsInUse() const;
  const ClothMaterial& material() const;

 private:
  void applyForces(double h);
  Eigen::Vector3d aerodynamicForce(int face) const;
  void updateStats() const;
  /// positions() and velocities() from the solver's numbering.
  void publish();

  /// The positions, masses, constraints, pins, tracking windows and colliders each substep's method reads and
  /// moves (src/core/physics/solver/cloth_state.h).
  std::unique_ptr<ClothState> state_;
  std::unique_ptr<SubstepMethod> method_;  ///< config.method's (solver/substep_method.h)
  MatrixX3iR F_;     ///< the rest mesh's faces, in its numbering
  MatrixX3dR Vel_;   ///< in the solver's numbering, as everything in state_
  /// The solver's numbering (mortonOrder of the rest positions): to_outer_[k] is the rest mesh's index of the
  /// solver's vertex k, to_inner_ the inverse.
  std::vector<int> to_outer_, to_inner_;
  MatrixX3dR X_out_, Vel_out_;  ///< positions() and velocities()
  std::vector<int> pinned_;     ///< setPinned's, in the rest mesh's numbering
  mutable std::vector<double> strain_;  ///< per edge, for the statistics
  mutable std::vector<char> pinched_;   ///< per vertex, for the statistics
  std::vector<char> held_in_step_;      ///< per vertex: held by the solver in a substep of the last step
  std::vector<int> vertex_face_begin_, vertex_faces_;        ///< faces around each vertex (CSR)
  MatrixX3dR face_force_;                                    ///< aerodynamic force per face this substep
  MatrixX3dR pin_from_, pin_to_;                             ///< the pins' targets at the step's start and end
  Eigen::Vector3d wind_ = Eigen::Vector3d::Zero();
  BodyPoseAt pose_at_;
  AdaptiveThreads thread_choice_;           ///< times the steps, chooses the threads
  mutable StepStats stats_;
  mutable bool stats_current_ = true;  ///< stats_ describes the positions (false after a step until lastStats())
};

}  // namespace gp
