#include "garment_prediction/core/body_collider.h"

#include "garment_prediction/core/mannequin.h"
#include "garment_prediction/core/mesh_collider.h"
#include "garment_prediction/core/primitive_collider.h"

namespace gp {

std::shared_ptr<BodyCollider> makeBodyCollider(const SmplBody& body) {
  const BodyModel& model = body.model();
  if (!model.primitives.empty()) {
    return std::make_shared<PrimitiveBodyCollider>(shapedPrimitives(model.primitives, body.betas()),
                                                   MannequinConfig().blend_m);
  }
  return std::make_shared<MeshBodyCollider>(TriangleMesh{body.restVertices(), model.faces}, body.weights());
}

}  // namespace gp
