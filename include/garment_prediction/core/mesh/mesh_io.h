#pragma once
// Triangle mesh files: OBJ/PLY/... import through assimp, OBJ and PLY export.

#include <string>

#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

/// Reads a triangle mesh (any format assimp reads; polygons are triangulated, duplicate vertices joined).
/// Throws FileError naming the file if it cannot be read, has no mesh or several, or the mesh is invalid.
TriangleMesh loadMesh(const std::string& path);

/// Writes an OBJ atomically (temporary name, then rename). Throws FileError.
void saveObj(const TriangleMesh& mesh, const std::string& path);

/// Writes an ASCII PLY with optional per-vertex RGB colours (#V x 3, 0..255) atomically. Throws FileError.
void savePly(const TriangleMesh& mesh, const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
             const std::string& path);

}  // namespace gp
