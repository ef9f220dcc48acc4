#pragma once
// Per-vertex values (a displacement, a blend shape) smoothed over a mesh's edges: each vertex's row moved halfway to
// the mean of its neighbours' rows, a number of times. A linear field is unchanged inside the mesh; a jump between
// neighbours (a field that parts at a crease) is spread over about as many rings as iterations.

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// `values` (#V x 3, one row per vertex of the faces F) smoothed `iterations` (>= 0) times as above; a vertex in no
/// face keeps its row. Throws InputError if F indexes past the rows.
MatrixX3dR smoothedOverEdges(MatrixX3dR values, const MatrixX3iR& F, int iterations);

}  // namespace gp
