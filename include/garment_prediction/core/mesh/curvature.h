#pragma once
// Per-vertex curvature measures of a triangle mesh (paper sec. 3.1).
//
// Gaussian curvature: Meyer, Desbrun, Schroeder, Barr, "Discrete differential-geometry operators for triangulated
// 2-manifolds" (2003): K_i = (2 pi - sum of the angles at i) / A_i with A_i the mixed Voronoi area (Voronoi area of
// non-obtuse triangles, area / 2 at an obtuse corner, area / 4 at the other corners of an obtuse triangle).
//
// Rayleigh-quotient curvature (the paper's eqs. 2-6, which cite GarNet++'s curvature of the 1-ring covariance; no
// copy of GarNet++ was available here, so this follows the paper's text and ../shared/design.md sec. 7): the
// covariance Sigma_i of the closed 1-ring {G_i} u {G_j : j shares an edge with i} about its mean, evaluated by the
// Rayleigh quotient RQ(Sigma, x) = x^T Sigma x / x^T x along the vertex normal and along each edge direction
// G_j - G_i instead of an eigen-solve. Since sigma_min <= RQ <= sigma_max, the smallest value estimates sigma_min
// (in practice the normal's: the spread out of the tangent plane) and the largest estimates sigma_max (the spread
// along the surface). We implement RQ_C = RQ_min / RQ_max in [0, 1]: 0 on a plane, growing as the 1-ring bends out
// of its tangent plane, so "flat is low, folded is high" for the deformation degree. For a regular 6-ring of radius
// r, to leading order: 0.071 (r / R)^2 on a sphere of radius R, 0.080 (r / R)^2 on a cylinder, 0.25 (r / R)^2 on a
// saddle of principal radii +-R (tested). Why the closed ring: with the open ring the neighbours of a vertex on a
// sphere lie on one circle in a plane, and the sphere would read as flat; with G_i included every bent surface
// reads as bent. Why the ratio: it is scale-free (the same cloth in cm or m, a large or a small garment), as the
// paper's thresholds need. Its value depends on the edge length relative to the fold radius, so thresholds belong to a mesh
// resolution (choose them from target fractions, see deformation_degree.h).

#include <Eigen/Core>

#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Meyer's mixed Voronoi area [m^2] per vertex of V (#V x 3 [m]) with faces F: the Voronoi area of non-obtuse
/// triangles, area / 2 at an obtuse corner and area / 4 at its other corners. The areas tile the surface: their sum
/// is the mesh's area. Faces below 1e-18 m^2 (collapsed) add nothing.
Eigen::VectorXd mixedVoronoiAreas(const MatrixX3dR& V, const MatrixX3iR& F);

/// Meyer's discrete Gaussian curvature [1/m^2] per vertex: K_i = (2 pi - sum of the angles at i) / A_i with A_i
/// from mixedVoronoiAreas, so sum K_i A_i is the total angle deficit (4 pi on a closed genus-0 mesh).
/// Border vertices use pi instead of 2 pi: 0 along a straight border of flat cloth, the turning angle over the
/// area at a corner. A crumpled vertex (a frame where skinning or a solver collapsed its faces) has almost no area
/// and would read as infinitely curved: A_i is floored at kCrumpledAreaFraction times the mean vertex area, so
/// |K| <= 2 pi / (kCrumpledAreaFraction * area / #V), a curvature radius of a few hundredths of the mean edge.
/// A mesh of no area gives K = 0. Never NaN for finite V.
inline constexpr double kCrumpledAreaFraction = 1e-3;
Eigen::VectorXd gaussianCurvature(const MatrixX3dR& V, const MatrixX3iR& F, const MeshTopology& topology);

/// Rayleigh-quotient curvature RQ_C in [0, 1] per vertex (see above). The normal is the area-weighted mean of the
/// incident face normals; where they cancel (degenerate or folded-flat fans) the eigenvector of Sigma's smallest
/// eigenvalue is used instead. A vertex whose ring has no spread (all points coincide) gets 0. Never NaN for finite V.
Eigen::VectorXd rayleighQuotientCurvature(const MatrixX3dR& V, const MatrixX3iR& F, const MeshTopology& topology);

}  // namespace gp
