#include "garment_prediction/core/mesh/mesh_io.h"

#include <ostream>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

TriangleMesh loadMesh(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene) throw FileError(path + ": cannot read mesh: " + importer.GetErrorString());
  if (scene->mNumMeshes != 1) {
    throw FileError(path + ": expected exactly one mesh, found " + std::to_string(scene->mNumMeshes));
  }
  const aiMesh* m = scene->mMeshes[0];
  TriangleMesh out;
  out.V.resize(m->mNumVertices, 3);
  for (unsigned i = 0; i < m->mNumVertices; ++i) out.V.row(i) << m->mVertices[i].x, m->mVertices[i].y, m->mVertices[i].z;
  int n = 0;
  out.F.resize(m->mNumFaces, 3);
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    if (m->mFaces[f].mNumIndices != 3) continue;  // points and lines after triangulation
    for (int k = 0; k < 3; ++k) out.F(n, k) = static_cast<int>(m->mFaces[f].mIndices[k]);
    ++n;
  }
  out.F.conservativeResize(n, 3);
  try {
    validateMesh(out, path);
  } catch (const InputError& e) {
    throw FileError(e.what());
  }
  return out;
}


void saveObj(const TriangleMesh& mesh, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# garment_prediction mesh: " << mesh.V.rows() << " vertices, " << mesh.F.rows() << " faces, metres\n";
    for (int i = 0; i < mesh.V.rows(); ++i) out << "v " << mesh.V(i, 0) << ' ' << mesh.V(i, 1) << ' ' << mesh.V(i, 2) << '\n';
    for (int f = 0; f < mesh.F.rows(); ++f) {
      out << "f " << mesh.F(f, 0) + 1 << ' ' << mesh.F(f, 1) + 1 << ' ' << mesh.F(f, 2) + 1 << '\n';
    }
  });
}

void savePly(const TriangleMesh& mesh, const Eigen::Matrix<unsigned char, Eigen::Dynamic, 3>& colors,
             const std::string& path) {
  const bool colored = colors.rows() == mesh.V.rows();
  if (colors.rows() != 0 && !colored) throw InputError(path + ": colours must have one row per vertex");
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\nelement vertex " << mesh.V.rows() << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (colored) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "element face " << mesh.F.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (int i = 0; i < mesh.V.rows(); ++i) {
      out << mesh.V(i, 0) << ' ' << mesh.V(i, 1) << ' ' << mesh.V(i, 2);
      if (colored) out << ' ' << int(colors(i, 0)) << ' ' << int(colors(i, 1)) << ' ' << int(colors(i, 2));
      out << '\n';
    }
    for (int f = 0; f < mesh.F.rows(); ++f) out << "3 " << mesh.F(f, 0) << ' ' << mesh.F(f, 1) << ' ' << mesh.F(f, 2) << '\n';
  });
}

}  // namespace gp
