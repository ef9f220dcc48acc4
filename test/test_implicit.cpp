// The implicit methods of ClothSolver (projective dynamics, Vertex Block Descent, Newton): each solves the implicit
// step it claims to, contact holds and the result does not depend on the thread count; projective dynamics' own.
#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/primitive_collider.h"
#include "garment_prediction/core/util/error.h"
#include "malloc_count.h"
#include "solver_fixtures.h"
#include "test_util.h"

namespace {

using gp_test::pinnedTop;
using gp_test::softSheet;
using gp_test::solverConfig;
using gp_test::tiltedSheet;

class ImplicitSolver : public testing::TestWithParam<gp::SolverMethod> {};

TEST_P(ImplicitSolver, ConvergedStepSatisfiesTheImplicitEulerEquations) {
  // m (x - y) / h^2 + dE/dx = 0 for every free vertex, with y = x_n + h v_n + h^2 g and E the edge springs'
  // k/2 (|d| - l)^2, evaluated here from the mesh alone. Fails on a wrong sign or weight in the right-hand
  // side, a pinned neighbour left out of it, or the inertia weighted as BDF2's; for VBD on a wrong spring gradient
  // or a vertex updated while a neighbour of its colour moves.
  const int n = 6;
  const gp::TriangleMesh sheet = tiltedSheet(n);
  const gp::ClothMaterial m = softSheet();
  gp::SolverConfig c = solverConfig(1, 600, GetParam());
  c.projective.chebyshev_rho = c.vbd.chebyshev_rho = 0.99;
  auto solver = pinnedTop(sheet, m, c, n);
  const double h = c.frame_dt_s, k = 1.0 / m.stretch_compliance;
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(sheet.V.rows());
  std::map<std::pair<int, int>, double> rest;
  for (int f = 0; f < sheet.F.rows(); ++f) {
    const Eigen::Vector3d a = sheet.V.row(sheet.F(f, 0)), b = sheet.V.row(sheet.F(f, 1)), cc = sheet.V.row(sheet.F(f, 2));
    for (int j = 0; j < 3; ++j) {
      mass[sheet.F(f, j)] += m.density_kg_m2 * 0.5 * (b - a).cross(cc - a).norm() / 3.0;
      const int u = sheet.F(f, j), v = sheet.F(f, (j + 1) % 3);
      rest[{std::min(u, v), std::max(u, v)}] = (sheet.V.row(u) - sheet.V.row(v)).norm();
    }
  }
  gp::MatrixX3dR x_prev = sheet.V, v_prev = gp::MatrixX3dR::Zero(sheet.V.rows(), 3);
  for (int step = 0; step < 3; ++step) {
    solver->step();
    const gp::MatrixX3dR& x = solver->positions();
    gp::MatrixX3dR r = gp::MatrixX3dR::Zero(x.rows(), 3);
    for (int i = 0; i < x.rows(); ++i) {
      const Eigen::RowVector3d y = x_prev.row(i) + h * v_prev.row(i) + h * h * c.gravity_m_s2.transpose();
      r.row(i) = mass[i] * (x.row(i) - y) / (h * h);
    }
    for (const auto& [e, l] : rest) {
      const Eigen::RowVector3d d = x.row(e.first) - x.row(e.second);
      const Eigen::RowVector3d f = k * (d.norm() - l) * d.normalized();
      r.row(e.first) += f;
      r.row(e.second) -= f;
    }
    double worst = 0.0;
    for (int i = n; i < x.rows(); ++i) worst = std::max(worst, r.row(i).norm() / (mass[i] * 9.81));
    EXPECT_LT(worst, 1e-3) << "step " << step << ": largest force residual, in units of the vertex's weight";
    v_prev = (x - x_prev) / h;
    x_prev = x;
  }
}

TEST_P(ImplicitSolver, SheetOnABallStaysOutsideAndThreadsChangeNothing) {
  // Fails if the contact penalty or the push-out is lost (the sheet falls through the ball), or if a parallel
  // loop's result depends on how it is split.
  auto run = [&](int threads) {
    gp::ClothMaterial m;  // cotton's defaults, with friction
    gp::SolverConfig c = solverConfig(4, 15, GetParam());
    c.threads = threads;
    const gp::TriangleMesh sheet = gp::makeGrid(16, 16, 1.0, 1.0, Eigen::Vector3d(-0.5, 0.6, -0.5),
                                                Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
    gp::ClothSolver solver(sheet, m, c);
    gp::SphereCollider ball;
    ball.center_m = Eigen::Vector3d(0.0, 0.25, 0.0);
    ball.radius_m = 0.25;
    solver.setSpheres({ball});
    double worst_inside_m = 0.0;
    for (int f = 0; f < 30; ++f) {
      solver.step();
      for (int i = 0; i < solver.positions().rows(); ++i) {
        const double d = (solver.positions().row(i).transpose() - ball.center_m).norm() - ball.radius_m;
        worst_inside_m = std::max(worst_inside_m, -d);
      }
    }
    EXPECT_LE(worst_inside_m, 0.0) << "threads " << threads;
    // The sheet, which starts 10 cm above the ball's top, came down onto it. (Its mean height, not its highest
    // vertex: Newton leaves a 5 cm tent of compressed cotton standing at the centre, a local minimum of the
    // energy that the sweeps' path does not find.)
    EXPECT_LT(solver.positions().col(1).mean(), 0.55);
    return solver.positions();
  };
  const gp::MatrixX3dR one = run(1), two = run(2);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, ImplicitSolver, testing::Values(gp::SolverMethod::kProjective, gp::SolverMethod::kVbd,
                                                         gp::SolverMethod::kNewton),
                         [](const testing::TestParamInfo<gp::SolverMethod>& i) { return gp::solverMethodName(i.param); });

TEST(ProjectiveSolver, AStepThatNeedsNoRefactorAllocatesNothing) {
  // A hanging sheet with no collider keeps its contact set (empty), so the factor is reused; one thread, so that
  // every allocation is on the counting thread. Fails on a temporary in the iterations or the solves.
  const int n = 8;
  gp::SolverConfig c = solverConfig(2, 10);
  c.threads = 1;
  auto solver = pinnedTop(tiltedSheet(n), softSheet(), c, n);
  solver->step();
  solver->step();
  EXPECT_EQ(gp::tools::allocationsOf([&] { solver->step(); }), 0);
}

TEST(ProjectiveSolver, BadSettingsAreRefusedByName) {
  gp::SolverConfig c = solverConfig(1, 1);
  c.projective.chebyshev_rho = 1.0;
  EXPECT_THROW(gp::validateSolverConfig(c), gp::InputError);
  c.projective.chebyshev_rho = 0.5;
  c.vbd.chebyshev_rho = -0.1;  // every method's settings, not only the configured one's
  EXPECT_THROW(gp::validateSolverConfig(c), gp::InputError);
  c.vbd.chebyshev_rho = 0.5;
  c.projective.contact_stiffness_n_m = 0.0;
  EXPECT_THROW(gp::validateSolverConfig(c), gp::InputError);
  c.projective.contact_stiffness_n_m = 1000.0;
  c.newton.contact_stiffness_n_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(gp::validateSolverConfig(c), gp::InputError);
  c.newton.contact_stiffness_n_m = 1000.0;
  EXPECT_NO_THROW(gp::validateSolverConfig(c));
  for (const int window : {-1, gp::kMaxAndersonWindow + 1}) {
    c.vbd.anderson_window = window;
    try {
      gp::validateSolverConfig(c);
      FAIL() << "anderson_window " << window << " was accepted";
    } catch (const gp::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("anderson_window"), std::string::npos) << e.what();
    }
  }
  try {
    gp::parseSolverMethod("multigrid");
    FAIL() << "an unknown method was accepted";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'multigrid'"), std::string::npos) << e.what();
  }
  for (const gp::SolverMethod m : {gp::SolverMethod::kXpbd, gp::SolverMethod::kProjective, gp::SolverMethod::kVbd,
                                   gp::SolverMethod::kNewton}) {
    EXPECT_EQ(gp::parseSolverMethod(gp::solverMethodName(m)), m);
  }
}

}  // namespace
