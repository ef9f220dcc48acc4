#pragma once
// A predicted garment pushed out of the body it is worn on: each vertex inside the body, or nearer its surface than
// the clearance, moved along the surface normal until it is the clearance outside (a few steps, each re-measured:
// a step undershoots where the surface curves); vertices pinched between two touching parts are left (there is no
// outside there). The body's collider chooses each vertex's parts where the vertex is (within the reach), and again
// for the vertices it pushed: one pushed out of one part can land in another that was not a candidate. Parts chosen
// once on the garment at rest instead (the part under a vertex at rest) missed the torso under lowered arms: of the
// shipped shirt's 450 vertices inside the body in that pose, 299 stayed inside.

#include <memory>
#include <vector>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/physics/colliders.h"

namespace gp {

struct BodyProjectionConfig {
  double clearance_m = 0.004;  ///< kept between a vertex and the body's surface [m], >= 0
  double reach_m = 0.05;       ///< parts within this of a vertex are its candidates [m], > 0
};

class BodyProjection {
 public:
  /// `body` must outlive the projection (a new one after its shape changes). Throws InputError on a setting out of
  /// range.
  explicit BodyProjection(const SmplBody& body, const BodyProjectionConfig& config = {});

  /// V (the garment's vertices at `pose`, N x 3 [m]) pushed out as above, on up to `threads` threads (the result does
  /// not depend on it). Returns how many vertices moved. Allocates nothing after the first call for N vertices.
  int project(const SmplPose& pose, MatrixX3fR& V, int threads = 1);

  const BodyProjectionConfig& config() const { return config_; }

 private:
  /// One round: the rows of X inside the body or within the clearance pushed out, in place; pushed[j] set for those.
  void pushOut(Eigen::Ref<MatrixX3dR> X, std::vector<char>& pushed, int threads);

  const SmplBody& body_;
  BodyProjectionConfig config_;
  std::shared_ptr<BodyCollider> collider_;
  MatrixX3dR projected_, subset_;  ///< scratch: every vertex, those the first round pushed (its first rows)
  std::vector<char> pushed_, near_;  ///< scratch
  std::vector<int> again_;         ///< scratch: the vertices of subset_
};

}  // namespace gp
