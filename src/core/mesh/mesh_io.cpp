#include "garment_prediction/core/mesh/mesh_io.h"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <ostream>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "garment_prediction/core/util/atomic_file.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"

namespace gp {

namespace {

/// A count from a header: a non-negative integer of at most kMaxMeshElements, else FileError.
size_t headerCount(const std::string& token, const std::string& path, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(token.c_str(), &end, 10);
  if (token.empty() || *end != '\0' || errno != 0 || v < 0) {
    throw FileError(path + ": the header's " + what + " '" + token + "' is not a count");
  }
  if (static_cast<unsigned long long>(v) > kMaxMeshElements) {
    throw FileError(path + ": the header claims " + token + " " + what + ", more than the " +
                    std::to_string(kMaxMeshElements) + " a mesh may have");
  }
  return static_cast<size_t>(v);
}

void requireRoom(size_t needed_bytes, size_t file_bytes, const std::string& path, const std::string& claim) {
  if (needed_bytes > file_bytes) {
    throw FileError(path + ": the header claims " + claim + ", which needs at least " + std::to_string(needed_bytes) +
                    " bytes; the file has " + std::to_string(file_bytes));
  }
}

/// assimp's OFF and PLY readers allocate what the header claims before reading it (a 1 KB OFF claiming 3.5e11
/// vertices took 15 GB): the counts are checked against the file's size first, at the fewest bytes an element
/// can take (ASCII OFF: "0 0 0\n" and "3 0 1 2\n"; PLY: 2 bytes per ASCII property, the types' sizes in binary).
void checkDeclaredCounts(const std::string& path, size_t file_bytes) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != "obj" && ext != "ply" && ext != "off") {
    throw FileError(path + ": mesh files are OBJ, PLY or OFF (by their extension)");
  }
  std::ifstream in(path, std::ios::binary);
  std::string first_line;
  std::getline(in, first_line);
  if (!first_line.empty() && first_line.back() == '\r') first_line.pop_back();
  in.seekg(0);
  std::string magic;
  in >> magic;
  // assimp falls back on other readers, or loops forever (a PLY whose first line is "ply" and garbage), when the
  // signature is off: the signature must be exact.
  if (ext == "ply" && first_line != "ply") throw FileError(path + ": not a PLY file (its first line must be 'ply')");
  const bool off_magic = magic.size() >= 3 && magic.size() <= 6 && magic.compare(magic.size() - 3, 3, "OFF") == 0;
  if (ext == "off" && !off_magic) throw FileError(path + ": not an OFF file (it must start with OFF)");
  if (ext == "off") {
    std::vector<std::string> counts;
    for (std::string tok; counts.size() < 3 && in >> tok;) {
      if (tok[0] == '#') {
        std::getline(in, tok);
        continue;
      }
      counts.push_back(tok);
    }
    if (counts.size() < 3) throw FileError(path + ": OFF header without vertex, face and edge counts");
    const size_t nv = headerCount(counts[0], path, "vertices"), nf = headerCount(counts[1], path, "faces");
    requireRoom(6 * nv + 8 * nf, file_bytes, path, counts[0] + " vertices and " + counts[1] + " faces");
    // assimp clamps a face index past the last vertex onto the last vertex, silently: checked here.
    std::string line;
    std::getline(in, line);
    for (size_t v = 0; v < nv && std::getline(in, line);) v += line.find_first_not_of(" \t\r") != std::string::npos;
    for (size_t f = 0; f < nf && std::getline(in, line);) {
      std::istringstream s(line);
      long long n = -1;
      if (!(s >> n)) continue;  // blank line
      for (long long k = 0; k < n; ++k) {
        long long index = -1;
        if (!(s >> index) || index < 0 || static_cast<size_t>(index) >= nv) {
          throw FileError(path + ": face " + std::to_string(f) + " has a vertex index outside 0.." + std::to_string(nv - 1));
        }
      }
      ++f;
    }
  } else if (ext == "ply") {
    std::string line, format;
    size_t needed = 0, count = 0, per_element = 0;
    bool ascii = true, ended = false;
    std::getline(in, line);
    const auto typeBytes = [&](const std::string& t) -> size_t {
      if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
      if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
      if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
      if (t == "double" || t == "float64") return 8;
      throw FileError(path + ": PLY property type '" + t + "' is unknown");
    };
    for (int lines = 0; std::getline(in, line); ++lines) {
      if (lines > 10000) throw FileError(path + ": PLY header without end_header in 10000 lines");
      std::istringstream s(line);
      std::string key;
      s >> key;
      if (key == "format") {
        s >> format;
        if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
          throw FileError(path + ": PLY format '" + format + "' is not ascii or binary");
        }
        ascii = format == "ascii";
      } else if (key == "element") {
        needed += count * per_element;
        std::string name, n;
        s >> name >> n;
        count = headerCount(n, path, name + " elements");
        per_element = 0;
      } else if (key == "property") {
        // Every type checked, in ASCII files too: assimp loops forever on an ASCII property of an unknown type
        // ("property floa 4", found by scripts/fuzz).
        std::string type, name;
        s >> type;
        size_t bytes = 0;
        if (type == "list") {
          std::string count_type, item_type;
          s >> count_type >> item_type >> name;
          bytes = typeBytes(count_type);
          typeBytes(item_type);
        } else {
          s >> name;
          bytes = typeBytes(type);
        }
        if (name.empty()) throw FileError(path + ": PLY header line " + std::to_string(lines + 2) + ": a property without a name");
        per_element += ascii ? 2 : bytes;
      } else if (key == "end_header") {
        // Alone on its line: assimp reads past an end_header followed by another byte than a line break ("end_header"
        // then a vertical tab and the body, found by scripts/fuzz) and never returns.
        if (line.find_last_not_of(" \t\r") + 1 != line.find("end_header") + std::string("end_header").size()) {
          throw FileError(path + ": PLY header line " + std::to_string(lines + 2) + ": end_header is not alone on its line");
        }
        ended = true;
        break;
      } else if (key != "comment" && key != "obj_info" && !key.empty()) {
        throw FileError(path + ": PLY header line " + std::to_string(lines + 2) + " starts with '" + key +
                        "', not format, element, property, comment or end_header");
      }
    }
    if (!ended) throw FileError(path + ": PLY header has no end_header");
    needed += count * per_element;
    requireRoom(needed, file_bytes, path, "its elements");
  }
}

}  // namespace

TriangleMesh loadMesh(const std::string& path) {
  checkDeclaredCounts(path, checkedFileSize(path, kMaxMeshBytes, "mesh"));
  Assimp::Importer importer;
  // Debian's assimp keeps its assertions: its triangulation step aborts the process on a face with two corners
  // among triangles (found by scripts/fuzz). Polygons are fanned here instead, points and lines skipped.
  const aiScene* scene = importer.ReadFile(path, aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure);
  if (!scene) throw FileError(path + ": cannot read mesh: " + importer.GetErrorString());
  if (scene->mNumMeshes != 1) {
    throw FileError(path + ": expected exactly one mesh, found " + std::to_string(scene->mNumMeshes));
  }
  const aiMesh* m = scene->mMeshes[0];
  TriangleMesh out;
  out.V.resize(m->mNumVertices, 3);
  for (unsigned i = 0; i < m->mNumVertices; ++i) out.V.row(i) << m->mVertices[i].x, m->mVertices[i].y, m->mVertices[i].z;
  size_t triangles = 0;
  for (unsigned f = 0; f < m->mNumFaces; ++f) triangles += m->mFaces[f].mNumIndices >= 3 ? m->mFaces[f].mNumIndices - 2 : 0;
  if (triangles > kMaxMeshElements) throw FileError(path + ": more than " + std::to_string(kMaxMeshElements) + " triangles");
  int n = 0;
  out.F.resize(static_cast<Eigen::Index>(triangles), 3);
  for (unsigned f = 0; f < m->mNumFaces; ++f) {
    const aiFace& face = m->mFaces[f];
    for (unsigned k = 2; k < face.mNumIndices; ++k) {  // a fan: convex polygons assumed
      out.F.row(n++) << static_cast<int>(face.mIndices[0]), static_cast<int>(face.mIndices[k - 1]),
          static_cast<int>(face.mIndices[k]);
    }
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
