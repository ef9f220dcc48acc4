#pragma once
// Adaptive Loop subdivision of a chosen set of faces with red-green closure (paper sec. 3.2: the high-deformation
// region is refined by Loop's rule). Loop, "Smooth subdivision surfaces based on triangles" (1987); red-green
// refinement after Bank, Sherman, Weiser (1983).
//
// Red faces are split 1-to-4 at their edge midpoints. A face with two or three split edges becomes red too (the
// closure repeats until nothing changes); a face with exactly one split edge is green: split 1-to-2 from that edge's
// new vertex to the opposite corner, so the refined and the unrefined parts meet without cracks or T-junctions.
// New (odd) vertices take Loop's edge mask, 3/8 (a + b) + 1/8 (c + d) with c, d the corners opposite the edge, and
// 1/2 (a + b) on a border edge, so hems and cuffs keep their polyline. Original (even) vertices stay where they are
// by default: the refined mesh then interpolates the simulation it was made from, instead of smoothing its folds.
// Loop's vertex mask (weights beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n) is an option for vertices whose
// whole fan is red and not on a border.

#include <vector>

#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct LoopConfig {
  bool smooth_original_vertices = false;  ///< apply Loop's vertex mask inside the red region
};

struct RefinedMesh {
  TriangleMesh mesh;                 ///< original vertices first (same indices), then one per split edge
  MeshTransfer from_source;          ///< refined vertex i = affine combination of source vertices (the masks)
  int num_red = 0;                   ///< source faces split 1-to-4 (requested and closure)
  int num_green = 0;                 ///< source faces split 1-to-2 (transition)
};

/// Refines the faces with refine[f] != 0 (and those the closure adds). `topology` is mesh's. Throws InputError if
/// `refine` does not have one entry per face. With nothing to refine the mesh is returned unchanged.
RefinedMesh refineLoopRedGreen(const TriangleMesh& mesh, const MeshTopology& topology, const std::vector<char>& refine,
                               const LoopConfig& config = {});

}  // namespace gp
