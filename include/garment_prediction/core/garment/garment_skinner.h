#pragma once
// The real-time garment: T_g(theta, D) = T_b(theta) + D skinned with the body's weights (paper eq. 8-10).
// Setup fixes the topology and the buffers; skin() allocates nothing. With pose blend shapes (a real SMPL) only
// the body vertices of the faces the garment is bound to are blended (their rows of posedirs are gathered once),
// not the whole body.

#include <memory>

#include "garment_prediction/core/garment/garment_binding.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp {

class GarmentSkinner {
 public:
  /// `body` must outlive the skinner; its shape is read at construction and by refreshShape(). The garment is bound
  /// at `at` (garment_binding.h: by default the template, so on a shaped body it starts graded to that shape).
  GarmentSkinner(const SmplBody& body, TriangleMesh garment_rest, BindingBody at = BindingBody::kTemplate);
  GarmentSkinner(const GarmentSkinner&) = delete;
  GarmentSkinner& operator=(const GarmentSkinner&) = delete;

  /// Re-anchors the garment on the body after the body's shape changed (keeps the offsets D).
  void refreshShape();

  /// Garment vertices for `pose` (SMPL frame [m]) into V_out, which is resized only on the first call.
  void skin(const SmplPose& pose, const Skeleton& skeleton, MatrixX3fR& V_out);

  const TriangleMesh& restMesh() const { return garment_; }
  const SmplBody& body() const { return body_; }
  const GarmentBinding& binding() const { return binding_; }
  int numVertices() const { return static_cast<int>(garment_.V.rows()); }

 private:
  void anchor(const MatrixX3dR& body_V, MatrixX3dR& G_out) const;
  void gatherBoundVertices();

  const SmplBody& body_;
  TriangleMesh garment_;
  GarmentBinding binding_;
  MatrixX3dR G_rest_;       ///< anchored rest garment for the current shape (zero pose)
  // Pose blend shapes only (models that have them):
  MatrixX3iR bound_corner_;         ///< #G x 3: the bound face's corners as indices into the gathered rows
  Eigen::MatrixXd bound_posedirs_;  ///< 3 #bound x 207: their rows of posedirs
  Eigen::VectorXd bound_blend_;     ///< scratch: 3 #bound, posedirs * feature
  MatrixX3dR G_blend_;              ///< scratch: garment re-anchored on the blended body
};

}  // namespace gp
