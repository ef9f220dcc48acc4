#pragma once
// The multi-precision mesh (paper sec. 3.2, 4.1): fine where the cloth folds, coarse where it stays flat.
//
// From per-vertex region labels (deformation_degree.h): faces with at least `min_high_corners` high corners are
// refined by adaptive Loop subdivision with red-green closure (adaptive_loop.h); the faces whose corners are all
// low are coarsened by QEM (region_coarsening.h); everything else is unchanged apart from the green transition faces.
// Refinement runs first, on the original mesh, so its masks read original vertices.
//
// Coarsening rate: we read the paper's "coarsening rate 0.2" as CGAL's Count_ratio_stop_predicate(0.2), the default
// of CGAL's Garland-Heckbert example: the low region keeps 20 % of its vertices. Its outline and the mesh borders
// cannot move, so a thin low region keeps more.
//
// Correspondence, both ways, as affine rows (mesh_transfer.h): every multi-precision vertex is a combination of
// original vertices (1 weight for an unchanged vertex, Loop's 4-weight edge mask for a new one, the barycentric
// coordinates of its closest point on the original rest mesh for a vertex a collapse placed), and every original
// vertex is a combination of multi-precision vertices (1 weight if it survived unchanged, else the barycentric
// coordinates of its closest point on the multi-precision rest mesh). Closest points keep to faces whose normals
// agree with the vertex's, so two layers of cloth close together do not swap. The multi-precision rest mesh is exactly
// mp_from_original applied to the original rest mesh (collapse placements are moved onto the original surface), so
// a sequence transferred frame by frame starts from it.

#include <vector>

#include "garment_prediction/core/multiprecision/deformation_degree.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct DivisionConfig {
  double coarsening_rate = 0.2;           ///< fraction of the low region's vertices kept, (0, 1]
  int min_high_corners = 2;               ///< a face is refined when at least this many corners are high, 1..3
  bool smooth_original_vertices = false;  ///< Loop's vertex mask inside the refined region (adaptive_loop.h)
  double max_edge_ratio = 3.0;            ///< coarsened edges at most this times the mean edge (0 = unbounded)
  double min_angle_deg = 10.0;            ///< no coarsened face with a sharper corner [deg]
};

struct DivisionTimings {
  double refine_ms = 0.0;
  double coarsen_ms = 0.0;
  double correspondence_ms = 0.0;
};

struct MultiPrecisionMesh {
  TriangleMesh mesh;                  ///< rest mesh [m], manifold and consistently oriented like the original
  std::vector<Region> labels;         ///< per vertex: new vertices of the refinement are high, placed ones low
  MeshTransfer mp_from_original;      ///< #V_mp rows over the original vertices
  MeshTransfer original_from_mp;      ///< #V_original rows over the multi-precision vertices
  int refined_faces = 0;              ///< original faces split 1-to-4
  int transition_faces = 0;           ///< original faces split 1-to-2 (green)
  int removed_vertices = 0;           ///< by the QEM collapses
  DivisionTimings timings;
};

/// Divides `rest` (an oriented 2-manifold, boundaries allowed) by `labels` (one per vertex). Throws InputError if
/// the mesh is invalid or not manifold (naming the edge or vertex), the labels do not match, or the config is out of
/// range. Throws Error if the result fails CGAL's validity check (a bug, not bad input).
MultiPrecisionMesh divideMesh(const TriangleMesh& rest, const std::vector<Region>& labels, const DivisionConfig& config = {});

/// Representation error of the division on one frame of the original mesh (#V_original x 3 [m]): the frame is
/// carried to the multi-precision mesh and back; per original vertex, the distance it moved [m].
Eigen::VectorXd roundTripError(const MultiPrecisionMesh& mp, const MatrixX3fR& frame);

}  // namespace gp
