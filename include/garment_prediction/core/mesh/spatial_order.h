#pragma once
// An order of points along a space-filling curve: points near in the order are near in space.

#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// The indices of X's rows sorted by their Morton code (10 bits an axis over the cube of X's largest extent; ties
/// by position, then index; a non-finite coordinate counts as the cube's low side). A mesh's vertices in this order
/// split into runs that are compact regions, so threads given contiguous runs share few cache lines.
std::vector<int> mortonOrder(const MatrixX3dR& X);

}  // namespace gp
