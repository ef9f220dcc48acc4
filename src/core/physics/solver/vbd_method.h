#pragma once
// Internal to ClothSolver: Vertex Block Descent (Chen et al., "Vertex Block Descent", SIGGRAPH 2024; the contract
// in cloth_solver.h). Each iteration of a substep is a sweep — a 3x3 Newton step per vertex on its local model
// of the implicit-Euler energy, the vertices of one colour in parallel, colours in turn — then the coarse
// correction on aggregates of vertices (vbd_coarse.cpp), then Anderson or Chebyshev acceleration.

#include <array>
#include <memory>
#include <vector>

#include <Eigen/SparseCholesky>

#include "contact_planes.h"
#include "implicit_system.h"
#include "self_contacts.h"
#include "garment_prediction/core/physics/edge_face_crossings.h"
#include "garment_prediction/core/util/timed_split.h"
#include "substep_method.h"

namespace gp {

/// The coarse matrix: each spring's transverse stiffness at least that of this strain, k times it (its Hessian
/// has none at rest length, where the first iterate finds most springs). Without it the coarse step along the
/// out-of-plane modes, resisted by mass and bending alone, was 175 m on a sheet hanging from a held row, its length
/// cut to 2e-6 by its line search, which left the coarse level idle; with it, a hammock's 30 sweeps went from 2.9 to
/// 1.2 mm of Newton's solution of the step (tests).
constexpr double kCoarseTransverseStrain = 1e-4;
/// The sweeps: a vertex's step longer than this fraction of its shortest spring is checked against its own
/// energy and halved (at most kStepHalvings times, else not taken) until it lowers it. The Hessian drops a
/// compressed spring's (negative) transverse stiffness, so a vertex in compression could step centimetres sideways:
/// the sheet held by a row buckled out of its plane, 6.6 cm in one sweep.
constexpr double kStepCheckFraction = 0.1;
constexpr int kStepHalvings = 4;
/// A vertex's step is retaken with the self-contact pairs it presses at most this many times.
constexpr int kSelfContactRounds = 3;

class VbdMethod final : public SubstepMethod {
 public:
  explicit VbdMethod(const VbdConfig& config) : config_(config) {}
  /// The colouring, the aggregates and the coarse matrix's pattern, the per-vertex tables.
  void build(const ClothState& state) override;
  void substep(ClothState& state, double h, double u) override;
  void positionsReset() override { self_.forgetSides(); }
  /// With untangle_rounds and self_collision: the cloth through itself moved back (contour_untangling.h), pinned
  /// vertices and those held in the last substep kept.
  void endOfStep(ClothState& state) override;
  const std::vector<char>* held() const override { return &contact_.held; }

 private:
  using SpMat = Eigen::SparseMatrix<double>;
  using PositionsMap = Eigen::Map<Eigen::VectorXd>;

  /// The edge and bending stencils' neighbours, then the colouring.
  void buildColouring(const ClothState& state);
  /// Colours (colour_begin_, colour_vertex_): no two vertices of one colour share a stencil or, with_self, one of
  /// the substep's self-contact pairs.
  void colourVertices(const ClothState& state, bool with_self);
  void buildAggregates(const ClothState& state);
  void buildCoarsePattern(const ClothState& state);
  void buildVertexTables(const ClothState& state);
  /// contact_.release: the vertices with an edge longer than hold_release_stretch x its rest length at the
  /// substep's start (state.X).
  void markStretchedHolds(const ClothState& state);

  // Vertex i's local model at the iterate state.P (the other vertices held): the energy's gradient g and its
  // (positive) Hessian H, term by term.
  /// Inertia, incident springs (compressive part dropped) and bending (Gauss-Newton).
  void elasticTerms(const ClothState& state, int i, double h, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;
  /// Friction against the plane's motion with the lagged normal force (IPC's smoothed potential), added.
  void frictionTerms(const ClothState& state, int i, double h, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;
  /// The plane's penalty as the in-contact piece's quadratic, extended to depth (which may be negative), added.
  void contactTerms(int i, double depth, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;
  /// The depth past the contact plane by the thickness (> 0: penetrating, the penalty acting) [m].
  double depthOf(const ClothState& state, int i) const;
  /// The vertex's Newton step on its local model: each penalty's piece (the body's plane, the self-contact pairs)
  /// the one the step ends in.
  Eigen::Vector3d vertexStep(const ClothState& state, int i, double h) const;
  /// The step with the body's contact plane on the local model g, H (the other terms in it): the free piece's if it
  /// stays out of contact, else the in-contact piece's. g and H get friction and the plane's terms.
  Eigen::Vector3d bodyContactStep(const ClothState& state, int i, double h, Eigen::Vector3d& g,
                                  Eigen::Matrix3d& H) const;
  /// Its share of the energy with it moved by dx.
  double localEnergy(const ClothState& state, int i, const Eigen::Vector3d& dx, double h) const;
  /// The self-contact's terms of vertex i at x, added: the pairs pressed at x or at one of the probes (no pair
  /// joins two vertices of one colour, so the others stay while the sweep moves i).
  void selfTerms(const ClothState& state, int i, const Eigen::Vector3d& x, const Eigen::Vector3d* probes,
                 int num_probes, Eigen::Vector3d& g, Eigen::Matrix3d& H) const;
  /// Whether vertex i at `next` presses a pair pressed neither at x nor at a probe.
  bool selfPressesMore(const ClothState& state, int i, const Eigen::Vector3d& x, const Eigen::Vector3d* probes,
                       int num_probes, const Eigen::Vector3d& next) const;
  double selfEnergy(const ClothState& state, int i, const Eigen::Vector3d& x) const;
  /// The whole energy at state.P (Anderson's safeguard): the implicit system's and the self-contact's.
  double energy(const ClothState& state, double h) const;

  /// Each bend's curvature sum_j K_j x_j at state.P.
  void computeCurvatures(const ClothState& state);
  /// One sweep over the colours, each split between the threads by the time they took (split_).
  void sweep(ClothState& state, double h);
  /// The sweep's step of vertex i (none if held or not finite): its local Newton step, halved where it raises the
  /// vertex's energy, and its bends' curvatures updated; concurrently only with vertices of its colour.
  void relaxVertex(ClothState& state, int i, double h);

  // The coarse level (vbd_coarse.cpp).
  /// This substep's springs and bends of the coarse level and its matrix (the Galerkin product of the Hessian at
  /// the first iterate), factored.
  void prepareCoarse(const ClothState& state, double h);
  /// This substep's terms of each aggregate's force (gather_): every listed spring and bend at each movable vertex.
  void listGatherTerms(const ClothState& state);
  /// Minus the energy's gradient summed per aggregate (coarse_rhs_).
  void computeCoarseForce(const ClothState& state, double h);
  /// s^T H s of the prolonged coarse step s with the Hessian at the iterate.
  double coarseCurvature(const ClothState& state, double h);
  /// The coarse correction: the solve, its length along the quadratic model, the step added to state.P.
  void coarseCorrection(ClothState& state, double h);

  // Anderson acceleration (Walker and Ni 2011) of the iteration, over the positions x as one vector.
  /// x minus the combination of the last `history` changes of result whose residual is least; false if the small
  /// system has no finite solution (x unchanged).
  bool extrapolate(PositionsMap& x, int history) const;

  VbdConfig config_;
  ImplicitSystem system_;
  ContactPlanes contact_;
  MatrixX3dR x_prev_;  ///< the iterate before the last (Chebyshev)
  MatrixX3dR x_iter_;  ///< the iterate at the start of the current iteration
  std::vector<int> colour_begin_, colour_vertex_;  ///< free vertices grouped by colour (CSR)
  std::vector<int> stencil_begin_, stencil_;       ///< each vertex's neighbours in a spring or bend (CSR)
  std::vector<int> vertex_colour_, colour_mark_, colour_fill_;  ///< the colouring's, kept to not allocate
  TimedSplit split_;  ///< each colour's parts for the threads (its vertices in contact cost more)
  bool self_on_ = false;                           ///< VbdConfig::self_collision
  SelfContacts self_;
  std::unique_ptr<EdgeFaceCrossings> crossings_;  ///< with untangle_rounds
  std::vector<char> pinned_flags_, fixed_;        ///< per vertex, for the untangling: pinned; pinned or held
  std::vector<int> push_out_;  ///< with self_on_: the free vertices pushed out of the body after the solve
  MatrixX3dR bend_curvature_;  ///< per bend: sum_j K_j x_j at the current iterate
  /// Per vertex, parallel to system_.bend_inc: what the sweeps and the gradient read of each of its bends.
  struct VertexBend {
    int bend;
    double K;               ///< the vertex's weight in the bend's curvature
    double w;               ///< k_bend K
    double rest_curvature;  ///< the bend's |rest curvature|
  };
  std::vector<VertexBend> vertex_bends_;
  /// Per vertex, parallel to system_.edge_inc: the sweeps' read of each of its springs (its other end and rest
  /// length), in one place rather than through the edge list.
  struct VertexSpring {
    int other;
    double rest;
  };
  std::vector<VertexSpring> vertex_springs_;
  std::vector<double> step_check_m2_;  ///< per vertex: (kStepCheckFraction x its shortest spring)^2 [m^2]
  std::vector<double> bend_hessian_;   ///< per vertex: sum of k_bend K^2 over its bends (Gauss-Newton, constant)

  // The coarse level: aggregates of free vertices (within two rings of a seed), a piecewise-constant prolongation
  // and the Galerkin product of the Hessian at the substep's first iterate, factored per substep.
  bool coarse_on_ = false;        ///< this substep's: coarse_correction and any aggregate
  std::vector<int> aggregate_of_;  ///< per vertex, -1 if pinned
  int aggregates_ = 0;
  BlockMatrix coarse_;  ///< 3 rows per aggregate
  std::vector<int> coarse_vertex_block_;                ///< per system row (vertex): its aggregate's diagonal block
  std::vector<std::array<int, 2>> coarse_edge_blocks_;  ///< per edge: blocks (A, B) and (B, A) of its aggregates
  std::vector<std::array<int, 16>> coarse_bend_blocks_;  ///< per bend: blocks of its vertices' aggregates
  Eigen::SimplicialLDLT<SpMat> coarse_ldlt_;
  MatrixX3dR gradient_;  ///< per vertex: inertia's, friction's and contact's part of the energy's gradient
  /// The springs and bends the coarse level sees: not those inside one aggregate, whose forces cancel in its sum
  /// (a spring's ends take opposite forces; a bend's weights sum to zero) and whose step is zero, unless one of
  /// their vertices is held this substep (coarse_edges_, coarse_bends_: the fixed ones, then the held ones' added).
  std::vector<int> coarse_edges_fixed_, coarse_bends_fixed_, coarse_edges_, coarse_bends_;
  std::vector<char> edge_inside_, bend_inside_;  ///< per spring, bend: inside one aggregate (all its vertices free)
  std::vector<char> edge_listed_, bend_listed_;  ///< marks while the held ones are added
  /// Per listed spring (at its first end), then per listed bend: its force, for the gradient.
  MatrixX3dR term_force_;
  std::vector<int> aggregate_row_begin_, aggregate_rows_;  ///< each aggregate's system rows, in order (CSR)
  struct GatherTerm {
    int row;        ///< of term_force_
    double weight;  ///< the force's weight at the vertex (-1 or 1 for a spring's ends, -K for a bend's)
  };
  std::vector<int> gather_begin_, gather_fill_;  ///< gather_ per aggregate (CSR), this substep's; fill: scratch
  std::vector<GatherTerm> gather_;
  MatrixX3dR prolonged_step_;  ///< per vertex: the coarse step of its aggregate (zero if pinned or held)
  Eigen::VectorXd coarse_rhs_, coarse_step_;  ///< 3 rows per aggregate
  Eigen::VectorXd coarse_force_;              ///< minus the gradient summed per aggregate
  Eigen::VectorXd coarse_inv_d_;              ///< 1 / the coarse factor's diagonal

  // Anderson: the last iterations' changes of residual (result - iterate) and of result, in a ring of
  // anderson_window columns.
  Eigen::MatrixXd anderson_dr_, anderson_dg_;
  Eigen::VectorXd anderson_r_, anderson_r_prev_, anderson_g_prev_, anderson_plain_;
};

}  // namespace gp
