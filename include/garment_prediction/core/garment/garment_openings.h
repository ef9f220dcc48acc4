#pragma once
// A garment's openings (its boundary loops: cuffs, hems, collar, waist) followed along the bones they sit on, so a
// sequence says how far a sleeve or a trouser leg has ridden up the limb: the centre of each loop, as an arc length
// along the chain of the bone nearest it at rest (a bone that gives its joint a direction, kSmplBoneChild: the
// joint's parent, the joint, its child), against the same at rest. A sleeve carried by its arm keeps its place
// whatever the pose; one drawn up the arm rises. On the spine's bones the chain runs up the body, so a hem or a
// collar that rides up reads negative there, and one between the hips and the spine may take either.

#include <array>
#include <vector>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct GarmentOpening {
  std::vector<int> vertices;  ///< the loop's vertices
  std::array<int, 3> chain;   ///< joints: parent, joint, child; the bone joint -> child is nearest at rest
  double rest_arc_m = 0.0;    ///< the loop's centre along the chain at rest, from its first joint [m]
};

/// The openings of a garment whose rest positions are V (#V x 3, with faces F) on the body posed as `rest`
/// (SMPL's kinematic tree), in the order of their lowest vertex index. Throws InputError on an index out of range.
std::vector<GarmentOpening> findGarmentOpenings(const MatrixX3dR& V, const MatrixX3iR& F, const Skeleton& rest);

/// How far the opening's centre at X (#V x 3 [m]) on the body posed as `posed` has moved along its chain toward
/// the chain's first joint since rest [m] (negative: away from it, down the limb). Throws InputError if X has
/// fewer rows than the opening's vertices need.
double openingRiseM(const GarmentOpening& opening, const MatrixX3dR& X, const Skeleton& posed);

}  // namespace gp
