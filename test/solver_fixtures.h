#pragma once
// Sheets and settings the solver tests share.

#include <cmath>
#include <memory>
#include <vector>

#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_solver.h"

namespace gp_test {

/// A soft sheet (100 N/m edges), no bending, damping or air: the implicit equations are then the test's own.
inline gp::ClothMaterial softSheet() {
  gp::ClothMaterial m;
  m.stretch_compliance = 1e-2;
  m.bend_stiffness_nm = 0.0;
  m.damping_per_s = 0.0;
  m.friction = 0.0;
  return m;
}

inline gp::TriangleMesh tiltedSheet(int n) {
  const double tilt = 0.6;  // from vertical, so the sheet swings
  return gp::makeGrid(n, n, 0.5, 0.5, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d(0.0, -std::cos(tilt), std::sin(tilt)));
}

/// The method at substeps x iterations, no air, fixed threads.
inline gp::SolverConfig solverConfig(int substeps, int iterations,
                                     gp::SolverMethod method = gp::SolverMethod::kProjective) {
  gp::SolverConfig c;
  c.method = method;
  c.substeps = substeps;
  c.stretch_iterations = iterations;
  c.air_density_kg_m3 = 0.0;
  c.adapt_threads = false;
  return c;
}

/// The sheet with its first n vertices pinned.
inline std::unique_ptr<gp::ClothSolver> pinnedTop(const gp::TriangleMesh& sheet, const gp::ClothMaterial& m,
                                                  const gp::SolverConfig& c, int n) {
  auto solver = std::make_unique<gp::ClothSolver>(sheet, m, c);
  std::vector<int> top;
  for (int i = 0; i < n; ++i) top.push_back(i);
  solver->setPinned(top);
  return solver;
}

}  // namespace gp_test
