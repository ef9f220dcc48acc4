#pragma once
// Meshes the mesh and multi-precision tests share.

#include <cmath>
#include <vector>

#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"
#include "garment_prediction/core/multiprecision/adaptive_loop.h"
#include "garment_prediction/core/physics/cloth_scene.h"

namespace gp_test {

/// n x n grid on the unit square in the z = 0 plane.
inline gp::TriangleMesh unitGrid(int n) {
  return gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
}

/// A closed sphere of radius r: the icosahedron refined `levels` times, projected onto the sphere.
inline gp::TriangleMesh icosphere(double r, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  gp::TriangleMesh m;
  m.V.resize(12, 3);
  m.V << -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, 0, 0, -1, t, 0, 1, t, 0, -1, -t, 0, 1, -t, t, 0, -1, t, 0, 1, -t, 0, -1,
      -t, 0, 1;
  m.F.resize(20, 3);
  m.F << 0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4,
      2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1;
  for (int l = 0; l <= levels; ++l) {
    for (int i = 0; i < m.V.rows(); ++i) m.V.row(i) = r * m.V.row(i).normalized();
    if (l == levels) break;
    m = gp::refineLoopRedGreen(m, gp::buildTopology(m.F, m.V.rows()), std::vector<char>(m.F.rows(), 1)).mesh;
  }
  return m;
}

}  // namespace gp_test
