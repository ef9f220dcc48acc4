#pragma once
// Internal to ClothSolver: the cloth's contact with its colliders (planes, spheres, the body's parts), as free
// functions of the solver's state: the surfaces near a point, the projection out of them, and the implicit
// methods' contact planes per vertex (VBD and Newton linearise each vertex's nearest surface once a substep).

#include <vector>

#include "cloth_state.h"

namespace gp {

/// The largest collision correction per substep over its duration [m/s], for every method (why: XPBD's collisions,
/// xpbd_method.cpp).
constexpr double kMaxCorrectionSpeed = 3.0;
/// The push-out's projections onto the surface of whichever body part a vertex is still inside, at most, after
/// the first push: in a crease between two parts (an arm lowered onto the torso, not facing it enough to pinch),
/// out of one part can be into the other; alternating, each projection leaves the cosine of the crease's angle of
/// the last one's depth. Onto the surface, not the thickness: in a gap narrower than twice the thickness there is
/// no such place, and projections to it went back and forth across the gap.
constexpr int kCreaseProjections = 6;
/// A vertex within this of a collider surface (beyond the thickness) at the substep's start, or predicted to be,
/// takes part in the implicit methods' contact for that substep [m].
constexpr double kContactReachM = 0.005;

/// Point x against sphere s where it is at fraction u of the frame: signed distance d [m], outward normal n, the
/// surface's motion over one substep m [m]. False at the centre (no direction).
bool sphereContact(const ClothState& state, const SphereCollider& s, const Eigen::Vector3d& x, double u, double& d,
                   Eigen::Vector3d& n, Eigen::Vector3d& m);

/// Point x of vertex i projected out of every collider in turn by the material's thickness (p); returns the
/// smallest distance to a surface [m] (-inf if pinched between body parts: p then on their mid-surface), with that
/// surface's normal and motion over the substep.
double contactProjection(const ClothState& state, int i, const Eigen::Vector3d& x, double u, Eigen::Vector3d& p,
                         Eigen::Vector3d& normal, Eigen::Vector3d& motion);

/// The nearest surface to point x of vertex i, every collider's on its own and the body's parts apart from each
/// other (BodyCollider::queryParts; never pinched): signed distance d [m], unit normal n, the surface's motion over
/// the substep m [m], and the plane's offset o (n . y - o is the distance of a point y near x, to first order).
/// False if there is none.
bool nearestSurface(const ClothState& state, int i, const Eigen::Vector3d& x, double u, double& d, Eigen::Vector3d& n,
                    Eigen::Vector3d& m, double& o);

/// VBD's and Newton's contact for one substep, per vertex (#V entries or rows): the plane of its nearest surface,
/// linearised at the substep's start, with a penalty k/2 depth^2 past the thickness, and friction whose normal
/// force is lagged from the last substep.
struct ContactPlanes {
  std::vector<char> held;    ///< pinched at the substep's start and moved with the body (hold_pinched)
  std::vector<char> release;  ///< per vertex, set by the method (empty: none): not held though pinched
  std::vector<char> active;  ///< in contact this substep: its plane below is set
  MatrixX3dR normal;         ///< the plane's unit normal
  MatrixX3dR motion;         ///< the surface's motion over the substep [m]
  std::vector<double> offset;     ///< n . y on the plane [m]
  std::vector<double> stiffness;  ///< the penalty's [N/m]: at least its own springs' (initContactPlanes)
  std::vector<double> normal_force;  ///< the penalty force at the end of the last substep, friction's now [N]
};

/// Planes for the state's #V vertices, none active or held: each penalty the larger of contact_stiffness_n_m and
/// the sum of its edges' stiffness k_edge [N/m] (a local step weighs the contact against its own springs alone:
/// with the default 1e7 N/m edges a 2000 N/m penalty let a sheet sink through a ball).
void initContactPlanes(const ClothState& state, double k_edge, double contact_stiffness_n_m, ContactPlanes& planes);

/// For each of `vertices` (the free ones): held (hold_pinched and pinched where it starts the substep: P moved with
/// the parts), or in contact within kContactReachM of its nearest surface where it starts or where inertia takes it,
/// that surface's plane taken (state.P is the prediction).
void selectContactPlanes(ClothState& state, const std::vector<int>& vertices, bool hold_pinched, double u,
                         ContactPlanes& planes);

/// Each of `vertices`' penalty force at the solve's end (state.P): the next substep's friction normal force.
void recordNormalForces(const ClothState& state, const std::vector<int>& vertices, ContactPlanes& planes);

/// The implicit methods' last word on contact: each of `vertices` still inside a surface after the solve is pushed
/// out (at most kMaxCorrectionSpeed over the substep h), those not `in_contact` for the solve counted in
/// state.late_contacts. Vertices `held` (may be null) stay.
void pushOutLateContacts(ClothState& state, const std::vector<int>& vertices, const std::vector<char>* held,
                         const std::vector<char>& in_contact, double h, double u);

}  // namespace gp
