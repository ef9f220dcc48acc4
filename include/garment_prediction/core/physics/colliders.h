#pragma once
// What cloth collides with: planes, spheres, and a body moving with its skeleton. A body collider gives the
// signed distance [m] of a point (negative inside), the outward normal, and how far the surface under the
// point moved since the previous pose (for friction). Implementations: the mannequin's analytic round cones
// (primitive_collider.h) and any skinned body mesh on a CGAL AABB tree (mesh_collider.h).

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct PlaneCollider {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  ///< unit, pointing to the free side
  double offset_m = 0.0;                              ///< plane: normal . x = offset
};

struct SphereCollider {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();  ///< current velocity (moving balls)
  double radius_m = 0.1;
};

/// One cloth point against the body.
struct BodyContact {
  double distance_m = 0.0;                                  ///< signed distance to the surface, < 0 inside
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();        ///< unit, outward
  Eigen::Vector3d surface_motion_m = Eigen::Vector3d::Zero();  ///< surface displacement since the previous pose
  /// The point is caught between two body parts that touch (an arm against the torso, a closing elbow), where no
  /// point is outside both. `normal` then points from the first part to the second and `distance_m` is the signed
  /// distance to their mid-surface along it: the cloth is held between the parts instead of being pushed through
  /// one of them.
  bool pinched = false;
};

/// A body as a collider, posed by SMPL skinning transforms (world_T_joint * translate(-J_rest)).
class BodyCollider {
 public:
  virtual ~BodyCollider() = default;
  /// The body's pose for the current substep; the previous pose is kept for surface motion.
  virtual void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) = 0;
  /// Chooses, for each cloth point X_i, the parts of the body within `radius_m` it can touch; once per frame, on
  /// up to `threads` threads (the result does not depend on it). `until`, if given, is the body's pose at the end
  /// of the step the candidates serve: a part within `radius_m` of the point then is a candidate too (an arm
  /// closing on the torso within one frame). Allocates only when X has more rows than any selection before.
  virtual void selectCandidates(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, int threads = 1,
                                const std::array<Eigen::Isometry3d, kNumJoints>* until = nullptr) = 0;
  /// selectCandidates without `until`, keeping only the points whose contact at X_i may be nearer than `within_m`
  /// (near[i] = 1, resized to X's rows): each point left out (near[i] = 0, no candidate, query false) has a contact
  /// at X_i at least `within_m` from the body and not pinched, so a caller that acts only on nearer contacts acts
  /// on the same points as after selectCandidates, and its contacts are the same. By default every point is kept.
  virtual void selectNear(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, double /*within_m*/,
                          std::vector<char>& near, int threads = 1) {
    selectCandidates(X, radius_m, threads);
    near.assign(X.rows(), 1);
  }
  /// Contact of point x, which is cloth point i of the last selectCandidates. False if it has no candidate.
  virtual bool query(int i, const Eigen::Vector3d& x, BodyContact& contact) const = 0;
  /// At most this many parts per point from queryParts.
  static constexpr int kMaxParts = 2;
  /// Contact of point x with each body part near it, never pinched: the part it is nearest and, for a body made of
  /// parts, the parts apart from that one in the rest pose (the torso under a lowered arm, the other leg), each as
  /// a surface of its own, so a solver can tell which surface it touches in a closing gap. Returns how many parts
  /// (0: no candidate). By default query's contact alone.
  virtual int queryParts(int i, const Eigen::Vector3d& x, std::array<BodyContact, kMaxParts>& parts) const {
    return query(i, x, parts[0]) ? 1 : 0;
  }
};

}  // namespace gp
