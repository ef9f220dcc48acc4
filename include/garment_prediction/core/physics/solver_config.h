#pragma once
// The cloth solver's settings (cloth_solver.h): what every method shares, and one Config per method with the
// method's contract. Scene files and a dataset's solver.yaml store them (solver_config_yaml.h).

#include <string>

#include <Eigen/Core>

namespace gp {

enum class SolverMethod { kXpbd, kProjective, kVbd, kNewton };

/// The largest VbdConfig::anderson_window.
constexpr int kMaxAndersonWindow = 16;

/// XPBD with small steps (SolverMethod::kXpbd; Macklin et al., "Small Steps in Physics Simulation", 2019): the
/// constraints, sweeps and collisions are described in cloth_solver.h. No allocation in a step.
struct XpbdConfig {
  bool long_range_attachments = true;  ///< tether free vertices to the pins (off: for comparison)
};

/// Projective dynamics (SolverMethod::kProjective; Bouaziz et al., "Projective Dynamics", 2014, with Wang's 2015
/// Chebyshev acceleration) solves the substep as an implicit-Euler minimisation: springs on the edges (stiffness
/// 1 / stretch_compliance), the same isometric bending and body contact as quadratic penalties, each local-global
/// iteration projecting every term onto its rest state (local, in parallel) and solving one sparse SPD system for
/// all vertices at once (global, prefactored). The global step carries support across the whole cloth in every
/// iteration, which Gauss-Seidel sweeps carry an edge or so; contact is a term of the same minimisation (vertices
/// within reach of the body at the substep's start), so it does not fight the solve. Friction is part of the
/// contact's projection (the tangential move cut by mu times the normal push); vertices that reach a collider
/// although they were not in contact at the substep's start are pushed out after the solve and counted
/// (StepStats::num_late_contacts). Tracking windows are projected after the solve; long-range attachments are not
/// used (the global step already reaches the pins). SolverConfig::stretch_iterations counts local-global
/// iterations. It allocates when it refactors (the sparse Cholesky's work space). Measured state: README, Cloth
/// physics.
struct ProjectiveConfig {
  /// Chebyshev acceleration's estimate of the iteration's spectral radius, in [0, 1); 0 = off.
  double chebyshev_rho = 0.9;
  /// Stiffness of the contact penalty per vertex [N/m] (a 1 N push costs 1 / this in depth), > 0.
  double contact_stiffness_n_m = 2000.0;
};

/// Vertex Block Descent (SolverMethod::kVbd; Chen et al., "Vertex Block Descent", SIGGRAPH 2024) minimises the same
/// implicit-Euler energy (the same springs, bending, contact penalty and friction) one vertex at a time: a 3x3
/// Newton step on each vertex's inertia, incident springs (Hessian projected to be positive), bending
/// (Gauss-Newton), contact planes taken at the substep's start (penalty k/2 depth^2) and friction (IPC's smoothed
/// Coulomb potential, Li et al. 2020, with the normal force lagged from the last substep: a fixed potential over the
/// substep), vertices of one colour of a greedy colouring of the edge and bending stencils in parallel, colours in
/// turn, and Chebyshev acceleration over the iterations. The contact penalty is at least the vertex's own spring
/// stiffness (a local step weighs contact against its springs alone). A vertex's penalty is piecewise quadratic
/// along its plane's normal; its step is the free piece's if that stays out of contact, else the in-contact
/// piece's (the exact minimiser of its local model, so a sweep cannot cycle across the plane). Local sweeps move
/// information a few rings per iteration, so after each sweep a coarse correction solves for one translation per
/// aggregate of vertices with the Galerkin product of the Hessian at the substep's first iterate (3x3 blocks per
/// aggregate), refactored per substep (its only allocation). Anderson acceleration extrapolates over the last
/// iterations, each a sweep and the coarse correction, and keeps the result only where the energy falls;
/// Chebyshev acceleration only without either. SolverConfig::stretch_iterations counts sweeps over all colours.
/// Measured state: README, Cloth physics.
struct VbdConfig {
  /// Chebyshev's estimate of the spectral radius, in [0, 1); 0 = off. Used without coarse_correction and Anderson.
  double chebyshev_rho = 0.9;
  /// Stiffness of the contact penalty per vertex [N/m], > 0; each vertex's is at least its springs' sum.
  double contact_stiffness_n_m = 2000.0;
  /// After each sweep, a correction on aggregates of vertices (two rings around a seed) with the Galerkin product
  /// of the Hessian (inertia, springs, bending, contact, friction), factored per substep.
  bool coarse_correction = true;
  /// Anderson acceleration over the iterations (Walker and Ni 2011), with Peng et al.'s 2018 energy safeguard: each
  /// iterate is the combination of the last this many iterations' results whose residual is least, kept only if
  /// the energy falls (else the plain iterate, and the history restarts); 0 = off, at most kMaxAndersonWindow.
  /// Off by default: on a hammock of cotton 5 made 30 sweeps 3.7x closer to Newton's solution, but on the walking
  /// shirt only 10 % closer at 4 x 20, for 14-17 % more time per frame (README, Cloth physics).
  int anderson_window = 0;
  /// Cloth pinched between two body parts at a substep's start (BodyContact::pinched) is held: it moves with the
  /// parts for that substep (their mean surface motion) and is released when they part ("flypaper", Baraff, Witkin
  /// and Kass 2003). Off: it is left to the nearest part's contact plane, and tears out of a closing gap.
  bool hold_pinched = false;
  /// With hold_pinched: a pinched vertex with an edge longer than this times its rest length at the substep's start
  /// is not held but left to its nearest part's contact plane, so cloth the parts carry apart slides out of the pinch
  /// instead of tearing (held throughout, the long sleeves' armpits had edges over 2x in 52 of CMU 01_01's 150 motion
  /// frames; released at 1.5, in none: docs/physics.md). 0: always held; else > 1.
  double hold_release_stretch = 0.0;
  /// The cloth's contact with itself (self_contacts.h): at each substep's start, the vertex-triangle pairs closer
  /// than self_query_m and the edge-edge pairs closer than self_edge_query_m (SelfContactFinder), each held
  /// self_thickness_m apart along the direction between its closest points there by a penalty (in the sweeps, the
  /// coarse step's length and Anderson's energy; the coarse matrix leaves it out). A pair keeps its direction for
  /// the substep, so one that crosses within it is pushed back to the side it started on; a pair from further than
  /// its query that crosses within one substep is not seen. The vertex-triangle query reaches a vertex's neighbours'
  /// triangles on a flat sheet (7-9 mm on the shipped garments), which a crumpling fan folds through within a
  /// substep. Vertices pressing another layer are not pushed out of the body after the solve (through the layer).
  /// No friction between layers.
  bool self_collision = false;
  double self_thickness_m = 0.003;  ///< the gap kept between two layers [m], > 0
  /// The pairs' penalty stiffness [N/m], >= 0; 0: a vertex's springs' on average (the body contact's floor).
  double self_stiffness_n_m = 0.0;
  double self_query_m = 0.008;       ///< vertex-triangle pairs closer than this take part [m], >= the thickness
  double self_edge_query_m = 0.004;  ///< edge-edge pairs closer than this take part [m], >= the thickness
  /// With self_collision, after each frame, cloth that has passed through itself is moved to shorten the
  /// intersection contour (contour_untangling.h): this many rounds of finding the edges through faces and moving each
  /// vertex (but pinned and held ones) by at most untangle_step_m; 0: off. The contact pairs take their side from
  /// where the cloth is, so layers crossed in a pinch (held cloth does not feel the other layer) stayed crossed
  /// (docs/physics.md, "The garment truth").
  int untangle_rounds = 0;
  double untangle_step_m = 0.0005;  ///< [m], > 0
};

/// Newton's method (SolverMethod::kNewton) minimises VBD's energy, with VBD's contact planes, held vertices and
/// friction, by global Newton steps: the whole Hessian (the same projected springs, Gauss-Newton bending, penalty
/// and friction blocks) factored by CHOLMOD's supernodal Cholesky every iteration, and a backtracking line search on
/// the energy. SolverConfig::stretch_iterations counts Newton iterations. A reference for VBD's per-step error at
/// the same step, not a real-time method: 8 s per frame at 4 x 8 on the 10k shirt. It allocates (the
/// factorisation and the solve).
struct NewtonConfig {
  double contact_stiffness_n_m = 2000.0;  ///< as VbdConfig's [N/m], > 0
  bool hold_pinched = false;              ///< as VbdConfig's
};

struct SolverConfig {
  SolverMethod method = SolverMethod::kXpbd;
  double frame_dt_s = 1.0 / 30.0;                               ///< one step() [s], > 0
  int substeps = 20;                                            ///< quality knob, >= 1
  Eigen::Vector3d gravity_m_s2 = Eigen::Vector3d(0, -9.81, 0);  ///< y up, like SMPL
  double air_density_kg_m3 = 1.2;                               ///< for wind forces
  /// Per substep: XPBD's stretch sweeps (lambda accumulated), the projective method's local-global iterations,
  /// VBD's sweeps over all colours, or Newton's iterations; >= 1.
  int stretch_iterations = 1;
  int threads = 2;  ///< worker threads at most, >= 1; results do not depend on it
  /// Times every step and runs on one thread when that is faster (another process busy on a core: OpenMP's
  /// spinning waits made the 10k shirt's step 4.2x slower on two threads; README, Cloth physics), trying the
  /// other count every AdaptiveThreads::kProbeSteps steps (adaptive_threads.h). Results do not depend on it.
  bool adapt_threads = true;
  /// Each method's own settings; only `method`'s are used.
  XpbdConfig xpbd;
  ProjectiveConfig projective;
  VbdConfig vbd;
  NewtonConfig newton;
};

/// Throws InputError naming the setting (every method's, not only the configured one's).
void validateSolverConfig(const SolverConfig& config);
/// "xpbd", "projective", "vbd" or "newton"; throws InputError naming the word otherwise.
SolverMethod parseSolverMethod(const std::string& name);
const char* solverMethodName(SolverMethod method);
/// Whether the configured method holds pinched cloth (VbdConfig::hold_pinched, NewtonConfig::hold_pinched; XPBD
/// and the projective method never do).
bool holdsPinched(const SolverConfig& config);

}  // namespace gp
