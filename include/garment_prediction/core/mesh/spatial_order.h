#pragma once
// An order of points along a space-filling curve: points near in the order are near in space.

#include <vector>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// The indices of X's rows sorted by their Morton code (10 bits an axis over X's bounding box; ties by index).
/// A mesh's vertices in this order split into runs that are compact regions, so threads given contiguous runs
/// share few cache lines.
std::vector<int> mortonOrder(const MatrixX3dR& X);

}  // namespace gp
