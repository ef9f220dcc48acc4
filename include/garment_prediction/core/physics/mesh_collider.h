#pragma once
// Any skinned body mesh as a collider (a real SMPL body, which has no analytic primitives). Each substep the body
// is posed by linear blend skinning; once per frame a CGAL AABB tree of the posed mesh gives every cloth point its
// closest face, and each substep's query measures the distance to that face as it moves.
//
// Sign: from the closest face's normal (the mesh must be closed and oriented outward, as SMPL is). Exact away
// from concave creases; in a crease the closest face of the two may give the wrong sign for points within about
// one edge length of the crease line. No pinch detection (there are no body parts to tell apart).
// selectCandidates rebuilds the tree and so allocates once per frame; setPose and query do not allocate.

#include <memory>

#include "garment_prediction/core/physics/colliders.h"
#include "garment_prediction/core/body/sparse_weights.h"

namespace gp {

class MeshBodyCollider : public BodyCollider {
 public:
  /// `rest`: the shaped body in its rest pose (SmplBody::restVertices and the model's faces); `weights` its
  /// skinning weights. Throws InputError on a mesh that fails validateMesh or weights of the wrong size.
  MeshBodyCollider(const TriangleMesh& rest, SparseWeights weights);
  ~MeshBodyCollider() override;

  void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) override;
  void selectCandidates(const MatrixX3dR& X, double radius_m, int threads = 1) override;  ///< one thread
  bool query(int i, const Eigen::Vector3d& x, BodyContact& contact) const override;

 private:
  struct Tree;  // CGAL, kept out of this header
  TriangleMesh rest_;
  SparseWeights weights_;
  MatrixX3dR V_, prev_V_;     ///< posed now and at the previous setPose
  Eigen::VectorXi face_;      ///< closest face per cloth point, -1 = none
  std::unique_ptr<Tree> tree_;
};

}  // namespace gp
