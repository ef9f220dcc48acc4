#pragma once
// An indexed triangle mesh and its validation.

#include <string>

#include <Eigen/Core>

namespace gp {

using MatrixX3dR = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3fR = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
using MatrixX3iR = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Triangle mesh: V #V x 3 [m], F #F x 3 vertex indices, counter-clockwise seen from outside.
struct TriangleMesh {
  MatrixX3dR V;
  MatrixX3iR F;
};

/// Throws InputError naming the problem: empty mesh, non-finite vertex, index out of range,
/// repeated index in a face, or a face of zero area (below `min_area_m2`). `what` names the mesh.
void validateMesh(const TriangleMesh& mesh, const std::string& what, double min_area_m2 = 1e-14);

/// Total surface area [m^2].
double surfaceArea(const TriangleMesh& mesh);

/// Mean edge length [m] (each undirected edge once).
double meanEdgeLength(const TriangleMesh& mesh);

/// Area-weighted vertex normals (#V x 3, unit; zero where the incident faces cancel or have no area).
MatrixX3dR vertexNormals(const TriangleMesh& mesh);

/// Smallest corner angle over all faces [rad] (0 if a face is degenerate); the mesh quality that slivers lower.
double minCornerAngle(const TriangleMesh& mesh);

/// Number of boundary edges (edges with one incident face).
int countBoundaryEdges(const TriangleMesh& mesh);

}  // namespace gp
