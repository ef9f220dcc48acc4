#include "garment_prediction/core/garment_skinner.h"

namespace gp {

GarmentSkinner::GarmentSkinner(const SmplBody& body, TriangleMesh garment_rest)
    : body_(body), garment_(std::move(garment_rest)) {
  validateMesh(garment_, "garment");
  binding_ = bindGarment(body_, garment_.V);
  refreshShape();
}

void GarmentSkinner::anchor(const MatrixX3dR& B, MatrixX3dR& G_out) const {
  const MatrixX3iR& F = body_.model().faces;
  for (int i = 0; i < G_out.rows(); ++i) {
    const int f = binding_.body_face[i];
    G_out.row(i) = binding_.barycentric(i, 0) * B.row(F(f, 0)) + binding_.barycentric(i, 1) * B.row(F(f, 1)) +
                   binding_.barycentric(i, 2) * B.row(F(f, 2)) + binding_.offset_m.row(i);
  }
}

void GarmentSkinner::refreshShape() {
  G_rest_.resize(garment_.V.rows(), 3);
  anchor(body_.restVertices(), G_rest_);
}

void GarmentSkinner::skin(const SmplPose& pose, const Skeleton& skeleton, MatrixX3fR& V_out) {
  if (V_out.rows() != G_rest_.rows()) V_out.resize(G_rest_.rows(), 3);
  if (!body_.hasPoseBlendShapes()) {
    skinLinearBlend(G_rest_, binding_.weights, skeleton.skinning, V_out);
    return;
  }
  // Pose blend shapes move the body under the garment: re-anchor on the blended rest body first.
  body_posed_ = body_.restVertices();
  body_.addPoseBlendShapes(pose, body_posed_);
  G_blend_.resize(G_rest_.rows(), 3);
  anchor(body_posed_, G_blend_);
  skinLinearBlend(G_blend_, binding_.weights, skeleton.skinning, V_out);
}

}  // namespace gp
