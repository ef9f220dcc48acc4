#include "garment_prediction/core/garment/garment_skinner.h"

#include <algorithm>

namespace gp {

GarmentSkinner::GarmentSkinner(const SmplBody& body, TriangleMesh garment_rest, BindingBody at)
    : body_(body), garment_(std::move(garment_rest)) {
  validateMesh(garment_, "garment");
  binding_ = bindGarment(body_, garment_.V, at);
  refreshShape();
  if (body_.hasPoseBlendShapes()) gatherBoundVertices();
}

void GarmentSkinner::anchor(const MatrixX3dR& B, MatrixX3dR& G_out) const {
  const MatrixX3iR& F = body_.model().faces;
  for (int i = 0; i < G_out.rows(); ++i) {
    const int f = binding_.body_face[i];
    G_out.row(i) = binding_.barycentric(i, 0) * B.row(F(f, 0)) + binding_.barycentric(i, 1) * B.row(F(f, 1)) +
                   binding_.barycentric(i, 2) * B.row(F(f, 2)) + binding_.offset_m.row(i);
  }
}

void GarmentSkinner::gatherBoundVertices() {
  const MatrixX3iR& F = body_.model().faces;
  std::vector<int> bound;  // body vertices of the bound faces, ascending
  for (int i = 0; i < binding_.body_face.size(); ++i) {
    for (int k = 0; k < 3; ++k) bound.push_back(F(binding_.body_face[i], k));
  }
  std::sort(bound.begin(), bound.end());
  bound.erase(std::unique(bound.begin(), bound.end()), bound.end());
  bound_corner_.resize(binding_.body_face.size(), 3);
  for (int i = 0; i < bound_corner_.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      bound_corner_(i, k) = static_cast<int>(std::lower_bound(bound.begin(), bound.end(), F(binding_.body_face[i], k)) -
                                             bound.begin());
    }
  }
  const Eigen::MatrixXd& posedirs = body_.model().posedirs;
  bound_posedirs_.resize(3 * bound.size(), posedirs.cols());
  for (size_t b = 0; b < bound.size(); ++b) bound_posedirs_.middleRows<3>(3 * b) = posedirs.middleRows<3>(3 * bound[b]);
  bound_blend_.resize(bound_posedirs_.rows());
  G_blend_.resize(garment_.V.rows(), 3);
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
  // Pose blend shapes move the body under the garment; the anchor is linear in the body vertices, so the garment
  // moves by the barycentric blend of its face's corner displacements (the offsets D are unchanged).
  bound_blend_.noalias() = bound_posedirs_ * poseFeature(pose);
  for (int i = 0; i < G_rest_.rows(); ++i) {
    G_blend_.row(i) = G_rest_.row(i);
    for (int k = 0; k < 3; ++k) {
      G_blend_.row(i) += binding_.barycentric(i, k) * bound_blend_.segment<3>(3 * bound_corner_(i, k)).transpose();
    }
  }
  skinLinearBlend(G_blend_, binding_.weights, skeleton.skinning, V_out);
}

}  // namespace gp
