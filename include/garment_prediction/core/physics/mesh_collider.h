#pragma once
// Any skinned body mesh as a collider (a real SMPL body, which has no analytic primitives). Each substep the body
// is posed by linear blend skinning; once per frame a CGAL AABB tree of the posed mesh gives every cloth point its
// closest face, and each substep's query measures the distance to that face as it moves.
//
// Sign: from the angle-weighted pseudo-normal of the closest feature (face, edge or corner; Baerentzen and Aanaes
// 2005), exact on a closed mesh oriented outward (as SMPL is), at creases too. A face collapsed by skinning (a
// closed elbow) is measured by its edges and corners; a point whose whole neighbourhood collapsed has no contact
// that substep rather than a NaN. No pinch detection (there are no body parts to tell apart).
// selectCandidates rebuilds the tree and so allocates once per frame; setPose and query do not allocate.

#include <memory>

#include "garment_prediction/core/physics/colliders.h"
#include "garment_prediction/core/body/sparse_weights.h"
#include "garment_prediction/core/mesh/mesh_topology.h"

namespace gp {

class MeshBodyCollider : public BodyCollider {
 public:
  /// `rest`: the shaped body in its rest pose (SmplBody::restVertices and the model's faces); `weights` its
  /// skinning weights. Throws InputError on a mesh that fails validateMesh or is not an oriented 2-manifold
  /// (buildTopology: the signs need one), or weights of the wrong size.
  MeshBodyCollider(const TriangleMesh& rest, SparseWeights weights);
  ~MeshBodyCollider() override;

  void setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) override;
  /// Builds the tree on one thread, queries it on `threads`; `until` is not used (one closest face per point).
  void selectCandidates(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, int threads = 1,
                        const std::array<Eigen::Isometry3d, kNumJoints>* until = nullptr) override;
  bool query(int i, const Eigen::Vector3d& x, BodyContact& contact) const override;

 private:
  struct Tree;  // CGAL, kept out of this header
  Eigen::Vector3d faceNormal(int f) const;                                 ///< unit, zero without area
  Eigen::Vector3d vertexPseudoNormal(int v) const;                         ///< angle-weighted, not normalized
  Eigen::Vector3d pseudoNormal(int f, const Eigen::Vector3d& bc) const;  ///< of the feature bc lies on
  int across(int f, int k) const;  ///< the face across edge k (corner k to k + 1) of face f, -1 on a border
  MeshTopology topology_;
  TriangleMesh rest_;
  SparseWeights weights_;
  MatrixX3dR V_, prev_V_;     ///< posed now and at the previous setPose
  Eigen::VectorXi face_;      ///< closest face per cloth point, -1 = none (the rows of the most points ever)
  int selected_ = 0;          ///< points of the last selectCandidates
  std::unique_ptr<Tree> tree_;
};

}  // namespace gp
