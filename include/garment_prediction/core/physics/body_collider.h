#pragma once
// The collider of a body: the mannequin (a model with primitives) by its analytic round cones, any other body (a
// real SMPL) by its skinned mesh. Used by the cloth scenes and by the GCN's projection out of the body.

#include <memory>

#include "garment_prediction/core/physics/colliders.h"
#include "garment_prediction/core/body/smpl_body.h"

namespace gp {

/// A collider for `body` at its current shape (make a new one after setShape).
std::shared_ptr<BodyCollider> makeBodyCollider(const SmplBody& body);

}  // namespace gp
