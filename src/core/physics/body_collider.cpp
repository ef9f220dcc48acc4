#include "garment_prediction/core/physics/body_collider.h"

#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/physics/mesh_collider.h"
#include "garment_prediction/core/physics/primitive_collider.h"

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
