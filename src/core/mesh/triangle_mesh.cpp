#include "garment_prediction/core/mesh/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <Eigen/Geometry>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
double faceArea(const TriangleMesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  return 0.5 * (b - a).cross(c - a).norm();
}

std::map<std::pair<int, int>, int> edgeFaceCounts(const TriangleMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (int f = 0; f < m.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      if (a > b) std::swap(a, b);
      ++count[{a, b}];
    }
  }
  return count;
}
}  // namespace

void validateMesh(const TriangleMesh& mesh, const std::string& what, double min_area_m2) {
  if (mesh.V.rows() == 0 || mesh.F.rows() == 0) throw InputError(what + ": mesh has no vertices or no faces");
  if (!mesh.V.allFinite()) throw InputError(what + ": a vertex position is not finite");
  const int n = static_cast<int>(mesh.V.rows());
  for (int f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= n) {
        throw InputError(what + ": face " + std::to_string(f) + " has vertex index " + std::to_string(mesh.F(f, k)) +
                         " outside [0, " + std::to_string(n) + ")");
      }
    }
    if (mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) || mesh.F(f, 0) == mesh.F(f, 2)) {
      throw InputError(what + ": face " + std::to_string(f) + " repeats a vertex");
    }
    if (faceArea(mesh, f) < min_area_m2) {
      throw InputError(what + ": face " + std::to_string(f) + " is degenerate (area " + std::to_string(faceArea(mesh, f)) +
                       " m^2)");
    }
  }
}

double surfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (int f = 0; f < mesh.F.rows(); ++f) area += faceArea(mesh, f);
  return area;
}

double meanEdgeLength(const TriangleMesh& mesh) {
  const auto edges = edgeFaceCounts(mesh);
  if (edges.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& e : edges) sum += (mesh.V.row(e.first.first) - mesh.V.row(e.first.second)).norm();
  return sum / static_cast<double>(edges.size());
}

MatrixX3dR vertexNormals(const TriangleMesh& mesh) {
  MatrixX3dR N = MatrixX3dR::Zero(mesh.V.rows(), 3);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a).transpose();  // twice the area times the unit normal
    for (int k = 0; k < 3; ++k) N.row(mesh.F(f, k)) += n;
  }
  for (int i = 0; i < N.rows(); ++i) {
    const double len = N.row(i).norm();
    if (len > 0.0) N.row(i) /= len;
  }
  return N;
}

double minCornerAngle(const TriangleMesh& mesh) {
  double smallest = M_PI;
  for (int f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, k)), b = mesh.V.row(mesh.F(f, (k + 1) % 3)),
                            c = mesh.V.row(mesh.F(f, (k + 2) % 3));
      smallest = std::min(smallest, std::atan2((b - a).cross(c - a).norm(), (b - a).dot(c - a)));
    }
  }
  return smallest;
}

int countBoundaryEdges(const TriangleMesh& mesh) {
  int n = 0;
  for (const auto& e : edgeFaceCounts(mesh)) n += e.second == 1 ? 1 : 0;
  return n;
}

}  // namespace gp
