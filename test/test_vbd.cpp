// Vertex Block Descent's own: the coarse level, Anderson acceleration, cloth held where pinched and released,
// its contact rules and its allocations.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <gtest/gtest.h>

#include "garment_prediction/core/util/adaptive_threads.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/primitive_collider.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/timed_split.h"
#include "malloc_count.h"
#include "solver_fixtures.h"
#include "test_util.h"

namespace {

using gp_test::pinnedTop;
using gp_test::softSheet;
using gp_test::solverConfig;
using gp_test::tiltedSheet;

/// Every joint at rest.
std::array<Eigen::Isometry3d, gp::kNumJoints> restPose() {
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  return pose;
}

/// The held-region tests' sheet: a quad whose vertex 0 is at y = 4.5 cm over the torso capsule (capsuleAlongX(0),
/// radius 5 cm), its other corners pinned out of reach at 30 cm; 4 substeps x 10, no gravity, one thread.
std::unique_ptr<gp::ClothSolver> heldCornerSheet(bool hold, gp::SolverMethod method = gp::SolverMethod::kVbd) {
  gp::MatrixX3dR corners(4, 3);
  corners << 0, 0.045, 0, 0.3, 0.045, 0, 0, 0.045, 0.1, 0.3, 0.045, 0.1;
  gp::SolverConfig c = solverConfig(4, 10, method);
  c.gravity_m_s2.setZero();
  c.vbd.hold_pinched = hold;
  c.threads = 1;
  auto solver = std::make_unique<gp::ClothSolver>(gp_test::quad(corners), softSheet(), c);  // faces 0 2 1, 1 2 3
  solver->setPinned({1, 2, 3});
  return solver;
}

TEST(VbdSolver, TheCoarseCorrectionCarriesTheLoadThatSweepsDoNot) {
  // A 24 x 24 sheet hanging from its top row, 1 substep of 10 sweeps per frame: local sweeps move the pins' support
  // a few rings each, so the sheet sags and stretches; the aggregates' correction carries it across the sheet in
  // one solve. Fails if the coarse step is lost, has the wrong sign, or is not summed per aggregate.
  auto strain = [](bool coarse) {
    gp::ClothMaterial m = softSheet();
    m.stretch_compliance = 1e-4;
    gp::SolverConfig c = solverConfig(1, 10, gp::SolverMethod::kVbd);
    c.vbd.coarse_correction = coarse;
    c.vbd.chebyshev_rho = 0.0;
    auto solver = pinnedTop(tiltedSheet(24), m, c, 24);
    for (int f = 0; f < 30; ++f) solver->step();
    EXPECT_TRUE(solver->positions().allFinite());
    return solver->lastStats().mean_stretch;
  };
  const double with = strain(true), without = strain(false);
  std::printf("hanging sheet, mean strain with the coarse correction %.3f %%, without %.3f %%\n", 100 * with, 100 * without);
  EXPECT_LT(with, 0.5 * without);
}

TEST(VbdSolver, ItsCoarseStepMovesTheSoftModesTowardsNewtonsSolutionOfTheSameStep) {
  // Cotton held at its two top corners, one substep per frame: it folds and swings, the soft (sideways, bending)
  // modes. VBD with the coarse level, 10 sweeps, against Newton's solution of the same substeps (converged, from
  // the same state every frame). Fails if the coarse matrix is the Galerkin product of an isotropic k I per spring
  // (it resists an aggregate's sideways drift as much as a stretch, so the coarse step moves only what stretches).
  const gp::TriangleMesh sheet = gp::makeGrid(24, 24, 1.0, 1.0, Eigen::Vector3d(-0.5, 1.0, 0.0), Eigen::Vector3d::UnitX(),
                                              -Eigen::Vector3d::UnitY());
  const gp::ClothMaterial m;
  gp::SolverConfig c = solverConfig(1, 10, gp::SolverMethod::kVbd);
  c.vbd.chebyshev_rho = 0.0;
  c.threads = 1;
  gp::SolverConfig n = c;
  n.method = gp::SolverMethod::kNewton;
  n.stretch_iterations = 30;
  gp::ClothSolver vbd(sheet, m, c), newton(sheet, m, n);
  vbd.setPinned({0, 23});
  newton.setPinned({0, 23});
  double worst_mm = 0.0;
  for (int f = 0; f < 20; ++f) {
    newton.reset(vbd.positions());  // (at rest: both start each frame from VBD's state, at zero velocity)
    vbd.reset(vbd.positions());
    vbd.step();
    newton.step();
    const double mean_mm = 1e3 * (vbd.positions() - newton.positions()).rowwise().norm().mean();
    worst_mm = std::max(worst_mm, mean_mm);
  }
  // Measured: 0.27 mm (0.10 with Anderson acceleration); with the isotropic coarse matrix 1.22 mm.
  std::printf("two-corner sheet: VBD with its coarse level at most %.2f mm from Newton's solution\n", worst_mm);
  EXPECT_LT(worst_mm, 0.6);
}

/// Cotton flat at rest, held along two opposite sides (a hammock): in its first frame it sags, the springs carrying
/// the load across the sheet. One substep per frame.
struct Hammock {
  gp::TriangleMesh sheet = gp::makeGrid(24, 24, 1.0, 1.0, Eigen::Vector3d(-0.5, 1.0, -0.5), Eigen::Vector3d::UnitX(),
                                        Eigen::Vector3d::UnitZ());
  gp::ClothMaterial material;
  std::vector<int> sides;
  Hammock() {
    for (int i = 0; i < 24; ++i) sides.push_back(i), sides.push_back(23 * 24 + i);
  }
  gp::SolverConfig vbd(int sweeps, int anderson_window) const {
    gp::SolverConfig c = solverConfig(1, sweeps, gp::SolverMethod::kVbd);
    c.vbd.chebyshev_rho = 0.0;
    c.vbd.anderson_window = anderson_window;
    c.threads = 1;
    return c;
  }
  /// The first frame's positions with solver settings c and the planes given.
  gp::MatrixX3dR firstFrame(const gp::SolverConfig& c, std::vector<gp::PlaneCollider> planes = {}) const {
    gp::ClothSolver solver(sheet, material, c);
    solver.setPinned(sides);
    solver.setPlanes(std::move(planes));
    solver.step();
    return solver.positions();
  }
  /// Newton's solution of the same step (converged).
  gp::MatrixX3dR newton() const {
    gp::SolverConfig c = vbd(30, 0);
    c.method = gp::SolverMethod::kNewton;
    return firstFrame(c);
  }
};

double meanDistanceMm(const gp::MatrixX3dR& a, const gp::MatrixX3dR& b) {
  return 1e3 * (a - b).rowwise().norm().mean();
}

TEST(VbdSolver, ASurfaceWithinReachButNotTouchedDoesNotStiffenTheCoarseStep) {
  // The hammock sags away from a ceiling 3 mm beyond its thickness: every vertex starts within contact reach, none
  // touches. VBD (10 sweeps) against Newton's solution of the same step (the ceiling changes nothing in it). Fails
  // if the coarse matrix takes the penalty's Hessian of every vertex within reach instead of those inside (its step
  // along the normal, the sag, is then held back: 7.1 mm instead of 3.8).
  const Hammock hammock;
  const gp::MatrixX3dR newton = hammock.newton();
  gp::PlaneCollider ceiling;
  ceiling.normal = -Eigen::Vector3d::UnitY();
  ceiling.offset_m = -(1.0 + hammock.material.thickness_m + 0.003);
  const double with = meanDistanceMm(hammock.firstFrame(hammock.vbd(10, 0), {ceiling}), newton);
  const double without = meanDistanceMm(hammock.firstFrame(hammock.vbd(10, 0)), newton);
  std::printf("hammock, VBD from Newton's solution: %.3f mm under a ceiling within reach, %.3f mm without\n", with,
              without);
  EXPECT_LT(with, 1.1 * without + 0.01);
}

TEST(VbdSolver, AndersonAccelerationBringsTheSweepsCloserToNewtonsSolution) {
  // The hammock's first frame at 30 sweeps, with and without Anderson acceleration, against Newton's solution.
  // Measured: 0.38 mm with a window of 5, 1.22 mm without (0.79 and 2.91 before the coarse matrix's floor on the
  // springs' transverse stiffness, kCoarseTransverseStrain). Fails if the
  // extrapolation is lost (theta ignored: the plain iterates), has the wrong sign, or mixes changes of residual
  // and of result from different iterations; and if the result depends on the thread count.
  const Hammock hammock;
  const gp::MatrixX3dR newton = hammock.newton();
  const gp::MatrixX3dR plain = hammock.firstFrame(hammock.vbd(30, 0));
  const gp::MatrixX3dR anderson = hammock.firstFrame(hammock.vbd(30, 5));
  gp::SolverConfig two = hammock.vbd(30, 5);
  two.threads = 2;
  EXPECT_EQ((hammock.firstFrame(two) - anderson).cwiseAbs().maxCoeff(), 0.0);
  const double with = meanDistanceMm(anderson, newton), without = meanDistanceMm(plain, newton);
  std::printf("hammock at 30 sweeps, from Newton's solution: %.3f mm with Anderson acceleration, %.3f mm without\n",
              with, without);
  EXPECT_LT(with, 0.5 * without);
}

TEST(VbdSolver, ClothPinchedBetweenBodyPartsMovesWithThemAndIsReleasedWhenTheyPart) {
  // Vertex 0 of a small sheet lies 5 mm inside a torso capsule and 5 mm inside an arm pressed onto it; the body
  // slides 1 cm per frame along the capsules' axis. Held, the vertex goes with the surface under it, exactly; left
  // to a contact plane, it is pushed out of one part or dragged by friction (fails if held vertices are solved
  // anyway, or held where they were without the surface's motion). Lifting the arm releases it: it leaves the torso
  // (fails if a vertex once held stays held).
  gp::MatrixX3dR corners(4, 3);  // vertex 0 in the pinch, the others out of both parts' reach
  corners << 0, 0.045, 0, 0.3, 0.045, 0, 0, 0.045, 0.1, 0.3, 0.045, 0.1;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  const Eigen::RowVector3d start = rest.V.row(0);
  auto run = [&](bool hold, gp::MatrixX3dR& after_release) {
    gp::SolverConfig c = solverConfig(4, 10, gp::SolverMethod::kVbd);
    c.gravity_m_s2.setZero();
    c.vbd.hold_pinched = hold;
    c.threads = 1;  // four vertices: a second thread only waits
    gp::ClothMaterial m = softSheet();
    m.friction = 0.3;
    gp::ClothSolver solver(rest, m, c);
    const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
    auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{torso, arm}, 0.0, 0.02);
    int frame = 0;
    double arm_drop_m = 0.31;  // the arm's bottom at y = 0.04: pressed on the torso over vertex 0
    solver.setBody(body, [&](double u) {
      auto pose = restPose();
      const Eigen::Vector3d slide(0.01 * (frame + u), 0.0, 0.0);
      pose[0].translation() = slide;
      pose[1].translation() = slide + Eigen::Vector3d(0.0, -arm_drop_m, 0.0);
      return pose;
    });
    for (; frame < 5; ++frame) solver.step();
    const Eigen::RowVector3d held = solver.positions().row(0);
    arm_drop_m = 0.0;  // the arm lifted 31 cm within the next frame
    for (; frame < 15; ++frame) solver.step();
    after_release = solver.positions();
    return held;
  };
  gp::MatrixX3dR released;
  const Eigen::RowVector3d held = run(true, released);
  EXPECT_NEAR((held - start - Eigen::RowVector3d(0.05, 0.0, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_GT(released(0, 1) - 0.0, 0.05) << "released from the torso (radius 5 cm): y " << released(0, 1);
  EXPECT_TRUE(released.allFinite());
  gp::MatrixX3dR unused;
  const Eigen::RowVector3d free = run(false, unused);
  EXPECT_GT((free - start - Eigen::RowVector3d(0.05, 0.0, 0.0)).norm(), 1e-3);
}

TEST(VbdSolver, AHeldVertexWhoseEdgeIsStretchedPastTheReleaseLimitSlidesOutOfThePinch) {
  // The pinch of the test above, the parts sliding 1 cm per frame for 15 frames, vertex 0's edge to the pinned
  // corner 10 cm across the slide stretching as the parts carry it. Held throughout, the edge reaches 1.8x; with
  // hold_release_stretch 1.3 the vertex is held exactly while its edges are shorter (fails if every pinched vertex
  // is released) and let go past it, so the edge ends between 1.2x and 1.35x (fails if the limit is not applied,
  // or compared with squared lengths unsquared: released at 1.14x).
  gp::MatrixX3dR corners(4, 3);
  corners << 0, 0.045, 0, 0.3, 0.045, 0, 0, 0.045, 0.1, 0.3, 0.045, 0.1;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  auto run = [&](double release, Eigen::RowVector3d& at_frame_5) {
    gp::SolverConfig c = solverConfig(4, 10, gp::SolverMethod::kVbd);
    c.gravity_m_s2.setZero();
    c.vbd.hold_pinched = true;
    c.vbd.hold_release_stretch = release;
    c.threads = 1;
    gp::ClothSolver solver(rest, softSheet(), c);
    solver.setPinned({1, 2, 3});
    const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
    auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{torso, arm}, 0.0, 0.02);
    int frame = 0;
    solver.setBody(body, [&](double u) {
      auto pose = restPose();
      const Eigen::Vector3d slide(0.01 * (frame + u), 0.0, 0.0);
      pose[0].translation() = slide;
      pose[1].translation() = slide + Eigen::Vector3d(0.0, -0.31, 0.0);
      return pose;
    });
    double worst = 0.0;
    for (; frame < 15; ++frame) {
      solver.step();
      if (frame == 4) at_frame_5 = solver.positions().row(0);
      worst = std::max(worst, (solver.positions().row(0) - solver.positions().row(2)).norm() / 0.1);
    }
    return worst;
  };
  Eigen::RowVector3d held_5, released_5;
  const double held = run(0.0, held_5), released = run(1.3, released_5);
  EXPECT_GT(held, 1.75);
  EXPECT_GT(released, 1.2) << "held until an edge nears the limit";
  EXPECT_LT(released, 1.35);
  EXPECT_NEAR((released_5 - corners.row(0) - Eigen::RowVector3d(0.05, 0.0, 0.0)).norm(), 0.0, 1e-9)
      << "held while its edges are within the limit (1.12x at frame 5)";
}

TEST(VbdSolver, OnASheetHeldByAPinchedRowTheCoarseLevelStillCarriesTheLoad) {
  // Cotton hanging in its own plane (gravity along it) from its first row, which is pinched between two body parts
  // (5 mm inside both) and held: Newton's solution of the step leaves it where it is. One substep, VBD at 20 sweeps
  // with its coarse level against without (5.9 mm). Measured 0.41 mm; 1.30 mm if the held row's springs are left out
  // of the coarse level with the other springs inside aggregates (their aggregates are then unanchored), 2.09 mm if
  // the coarse matrix has no transverse stiffness at rest length (its step along the out-of-plane modes is metres
  // long and cut to nothing), 2.69 mm if the sweeps take steps that raise a vertex's energy (the sheet buckles out
  // of its plane, by 6.6 cm in one sweep): each fails.
  const gp::TriangleMesh sheet = gp::makeGrid(12, 12, 0.3, 0.3, Eigen::Vector3d(-0.15, 0.045, 0.0),
                                              Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  // Two thin parts (1.5 cm radius) 5 mm into the row from either side, the next row beyond their contact reach.
  gp::BodyPrimitive below = gp_test::capsuleAlongX(0.035), above = gp_test::capsuleAlongX(0.365, 1);
  below.ra_m = below.rb_m = above.ra_m = above.rb_m = 0.015;
  auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{below, above}, 0.0, 0.02);
  auto pose = restPose();
  pose[1].translation() = Eigen::Vector3d(0.0, -0.31, 0.0);  // (apart at rest)
  const auto firstFrame = [&](gp::SolverMethod method, int iterations, bool coarse, int& held) {
    gp::SolverConfig c = solverConfig(1, iterations, method);
    c.vbd.chebyshev_rho = 0.0;
    c.gravity_m_s2 = Eigen::Vector3d(0.0, 0.0, 9.81);
    c.vbd.hold_pinched = c.newton.hold_pinched = true;
    c.vbd.coarse_correction = coarse;
    c.threads = 1;
    gp::ClothSolver solver(sheet, gp::ClothMaterial(), c);
    solver.setBody(body, [&](double) { return pose; });
    solver.step();
    held = solver.lastStats().num_held;
    return solver.positions();
  };
  int held_vbd = 0, held_sweeps = 0, held_newton = 0;
  const gp::MatrixX3dR vbd = firstFrame(gp::SolverMethod::kVbd, 20, true, held_vbd);
  const gp::MatrixX3dR sweeps = firstFrame(gp::SolverMethod::kVbd, 20, false, held_sweeps);
  const gp::MatrixX3dR newton = firstFrame(gp::SolverMethod::kNewton, 30, false, held_newton);
  EXPECT_EQ(held_vbd, 12);
  EXPECT_EQ(held_sweeps, 12);
  EXPECT_EQ(held_newton, 12);
  const double with = meanDistanceMm(vbd, newton), without = meanDistanceMm(sweeps, newton);
  std::printf("sheet held by a pinched row, from Newton's solution: VBD %.3f mm with its coarse level, %.3f mm "
              "without\n", with, without);
  EXPECT_LT(with, 0.12 * without);
}

TEST(VbdSolver, TheHeldRegionIsEveryVertexHeldInASubstepNotOnlyThosePinchedAtTheStepsEnd) {
  // The pinch of the test above, the body sliding 5 cm per frame, the other corners pinned, and the arm lifted
  // only at the frame's last substep: vertex 0 is held (dragged along) for three substeps and is no longer pinched
  // when the step ends. Only its edges stretch (the others join pinned corners), and they are in the held region:
  // the strain outside it is 0 (fails if the statistic looks only at the pinch at the step's end), and the vertex
  // counts as held (fails if the count is of the end's pinch, or of the last substep's hold).
  for (const bool hold : {true, false}) {
    auto sheet = heldCornerSheet(hold);  // the pinned corners: the sheet cannot follow vertex 0, its edges stretch
    gp::ClothSolver& solver = *sheet;
    const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
    auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{torso, arm}, 0.0, 0.02);
    solver.setBody(body, [&](double u) {
      auto pose = restPose();
      const Eigen::Vector3d slide(0.05 * u, 0.0, 0.0);
      pose[0].translation() = slide;
      pose[1].translation() = slide + Eigen::Vector3d(0.0, u < 1.0 ? -0.31 : 0.0, 0.0);
      return pose;
    });
    solver.step();
    const gp::StepStats& stats = solver.lastStats();
    EXPECT_EQ(stats.num_pinched, 0) << "hold " << hold;
    EXPECT_EQ(stats.num_held, hold ? 1 : 0);
    if (hold) {
      ASSERT_GT(stats.max_stretch, 0.01) << "vertex 0's edges must be stretched";
      EXPECT_EQ(stats.max_stretch_unheld, 0.0);
    } else {
      EXPECT_DOUBLE_EQ(stats.max_stretch_unheld, stats.max_stretch);
    }
  }
}

TEST(VbdSolver, AHeldOrPinnedVertexIsNotCountedAmongTheDeepTheSolverMoves) {
  // Vertex 0 is pinched between the torso and a ball-shaped arm pressed on it, 5 mm inside both; in the frame's last
  // substep the torso slides 20 cm along its axis, and the held vertex moves with the parts' mean motion, 10 cm:
  // off the arm (no longer pinched) and still 5 mm inside the torso. It is deep and held in the step: counted in
  // num_deep, not in num_deep_unheld (fails if the unheld count is all the deep, or leaves out only the pinched).
  // Corner 1, pinned, is 5 mm inside the slid torso too: VBD lifts it out; XPBD leaves it there, deep and not
  // among the vertices the solver moves (fails if the pinned are counted).
  for (const bool hold : {true, false}) {
    auto sheet = heldCornerSheet(hold, hold ? gp::SolverMethod::kVbd : gp::SolverMethod::kXpbd);
    gp::ClothSolver& solver = *sheet;
    gp::BodyPrimitive arm;
    arm.a_m = arm.b_m = {0.0, 0.40, 0.0};
    arm.ra_m = arm.rb_m = 0.05;
    arm.joint = 1;
    auto body = std::make_shared<gp::PrimitiveBodyCollider>(
        std::vector<gp::BodyPrimitive>{gp_test::capsuleAlongX(0.0), arm}, 0.0, 0.02);
    solver.setBody(body, [&](double u) {
      auto pose = restPose();
      pose[0].translation() = Eigen::Vector3d(u > 0.8 ? 0.2 : 0.0, 0.0, 0.0);
      pose[1].translation() = Eigen::Vector3d(0.0, -0.31, 0.0);  // the arm's bottom at y = 0.04
      return pose;
    });
    solver.step();
    const gp::StepStats& stats = solver.lastStats();
    if (hold) {
      EXPECT_EQ(stats.num_pinched, 0);
      ASSERT_EQ(stats.num_held, 1);
      EXPECT_NEAR(solver.positions()(0, 0), 0.1, 1e-9) << "moved with the parts' mean motion";
      EXPECT_EQ(stats.num_deep, 1);
      EXPECT_EQ(stats.num_deep_unheld, 0);
    } else {
      EXPECT_EQ(stats.num_held, 0);
      ASSERT_GE(stats.num_deep, 1);
      EXPECT_EQ(stats.num_deep_unheld, stats.num_deep - 1) << "XPBD: all the deep but the pinned corner";
    }
  }
}

TEST(VbdSolver, AVertexStartingInsideAPartLeavesItByTheSideItStartsOn) {
  // Vertex 0 starts 2 cm inside a capsule of radius 5 cm, on its top side; gravity (36 m/s^2, one 1/30 s substep)
  // predicts it 1 cm below the axis, where the nearest surface is the bottom and nearer to the prediction (4 cm)
  // than the top to the start (2 cm) is deep. It must leave by the top (the nearer reading's plane, the old rule,
  // pushed it out of the bottom: this test failed on it).
  gp::MatrixX3dR corners(4, 3);  // the pinned corners out of the capsule's reach
  corners << 0, 0.03, 0, 0.3, 0.03, 0, 0, 0.03, 0.3, 0.3, 0.03, 0.3;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  gp::SolverConfig c = solverConfig(1, 10, gp::SolverMethod::kVbd);
  c.gravity_m_s2 = Eigen::Vector3d(0.0, -36.0, 0.0);
  c.threads = 1;
  gp::ClothSolver solver(rest, softSheet(), c);
  solver.setPinned({1, 2, 3});
  auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{gp_test::capsuleAlongX(0.0)},
                                                          0.0, 0.02);
  solver.setBody(body, [](double) { return restPose(); });
  solver.step();
  EXPECT_GT(solver.positions()(0, 1), 0.05) << "left by the top";
  EXPECT_EQ(solver.lastStats().num_inside, 0);
}

TEST(VbdSolver, AVertexInACreaseBetweenTwoPartsEndsOutsideBoth) {
  // An arm (radius 3 cm) leaning 28 degrees over the torso (radius 5 cm), the two apart at rest; vertex 0 starts
  // 10 mm inside the torso and 8 mm inside the arm on the side the arm leans to, where the two outward normals are
  // 118 degrees apart (not facing enough to pinch). Out of the torso is into the arm and out of the arm into the
  // torso: pushed out of one part only, it ended 3.1 mm inside the other (this test failed on it).
  const double phi = 28.0 * M_PI / 180.0;
  const Eigen::Vector3d axis(std::sin(phi), std::cos(phi), 0.0), crossing(0.0, 0.05, 0.0), lifted(0.0, 0.5, 0.0);
  gp::BodyPrimitive arm;
  arm.a_m = crossing + lifted - 0.1 * axis;
  arm.b_m = crossing + lifted + 0.3 * axis;
  arm.ra_m = arm.rb_m = 0.03;
  arm.joint = 1;
  gp::MatrixX3dR corners(4, 3);  // vertex 0 in the crease, the pinned corners out of both parts' reach
  corners << 0.0196, 0.040, 0, 0.3, 0.040, 0, 0.0196, 0.040, 0.3, 0.3, 0.040, 0.3;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  gp::SolverConfig c = solverConfig(4, 10, gp::SolverMethod::kVbd);
  c.gravity_m_s2.setZero();
  c.threads = 1;
  gp::ClothSolver solver(rest, softSheet(), c);
  solver.setPinned({1, 2, 3});
  const std::vector<gp::BodyPrimitive> parts = {gp_test::capsuleAlongX(0.0), arm};
  auto body = std::make_shared<gp::PrimitiveBodyCollider>(parts, 0.0, 0.02);
  solver.setBody(body, [&](double) {
    auto pose = restPose();
    pose[1].translation() = -lifted;
    return pose;
  });
  for (int frame = 0; frame < 3; ++frame) {
    solver.step();
    const gp::StepStats& stats = solver.lastStats();
    EXPECT_EQ(stats.num_pinched, 0) << "frame " << frame;
    EXPECT_LT(stats.max_penetration_m, 0.001) << "frame " << frame;
  }
  EXPECT_TRUE(solver.positions().allFinite());
}

TEST(VbdSolver, APinnedVertexWhoseTargetIsInsideThePartIsKeptOnItsSurface) {
  // Vertex 0 pinned 2 cm inside a capsule (a waistband pinned to the skinned body where a hip's capsule reaches
  // through it): VBD keeps it at the thickness outside, XPBD where it is pinned.
  gp::MatrixX3dR corners(4, 3);
  corners << 0, 0.03, 0, 0.3, 0.03, 0, 0, 0.03, 0.3, 0.3, 0.03, 0.3;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  for (const gp::SolverMethod method : {gp::SolverMethod::kVbd, gp::SolverMethod::kXpbd}) {
    gp::SolverConfig c = solverConfig(2, 10, method);
    c.gravity_m_s2.setZero();
    c.threads = 1;
    const gp::ClothMaterial material = softSheet();
    gp::ClothSolver solver(rest, material, c);
    solver.setPinned({0});
    auto body = std::make_shared<gp::PrimitiveBodyCollider>(
        std::vector<gp::BodyPrimitive>{gp_test::capsuleAlongX(0.0)}, 0.0, 0.02);
    solver.setBody(body, [](double) { return restPose(); });
    solver.step();
    const double y = solver.positions()(0, 1);
    if (method == gp::SolverMethod::kVbd) {
      EXPECT_NEAR(y, 0.05 + material.thickness_m, 1e-9);
    } else {
      EXPECT_DOUBLE_EQ(y, 0.03);
    }
  }
}

TEST(VbdSolver, AStepWithTheCoarseCorrectionAllocatesOnlyInItsFactorisation) {
  // The sweeps and the coarse solve allocate nothing; refactoring the coarse matrix each substep does (the sparse
  // Cholesky's work space): the count must not grow with the sweeps, with Anderson acceleration or without.
  for (const int window : {0, 5}) {
    gp::SolverConfig c = solverConfig(1, 2, gp::SolverMethod::kVbd);
    c.vbd.anderson_window = window;
    auto few = pinnedTop(tiltedSheet(8), softSheet(), c, 8);
    c.stretch_iterations = 20;
    auto many = pinnedTop(tiltedSheet(8), softSheet(), c, 8);
    few->step();
    many->step();
    EXPECT_EQ(gp::tools::allocationsOf([&] { few->step(); }), gp::tools::allocationsOf([&] { many->step(); }))
        << "anderson_window " << window;
  }
}

TEST(TimedSplit, PartsTileEachLoopAndMoveUntilTheThreadsTakeTheSameTime) {
  // Three threads over a loop whose first 30 % of items cost 5x the rest (a cloth's contact region): the parts
  // always tile the items, and the recorded times (the parts' costs) end within 5 % of each other. Fails on
  // parts with gaps or overlaps, on a rebalance that moves the bounds the wrong way or by the item counts alone
  // (the even split's times are 4.6 : 1 : 1 here), and on a loop left unbalanced beside another.
  gp::TimedSplit split;
  split.resize(2, 3);
  const int n = 1000;
  const auto cost = [](int k) { return k < 300 ? 5.0 : 1.0; };
  const auto partCost = [&](int loop, int t) {
    const auto [first, last] = split.part(loop, n, t);
    double c = 0.0;
    for (int k = first; k < last; ++k) c += cost(k);
    return c;
  };
  for (int round = 0; round < 30; ++round) {
    for (int loop = 0; loop < 2; ++loop) {
      int next = 0;
      for (int t = 0; t < 3; ++t) {
        const auto [first, last] = split.part(loop, n, t);
        EXPECT_EQ(first, next);
        EXPECT_LE(first, last);
        next = last;
        split.record(loop, t, partCost(loop, t));
      }
      EXPECT_EQ(next, n);
    }
    split.rebalance();
  }
  for (int loop = 0; loop < 2; ++loop) {
    const double a = partCost(loop, 0), b = partCost(loop, 1), c = partCost(loop, 2);
    EXPECT_LT(std::max({a, b, c}), 1.05 * std::min({a, b, c})) << a << " " << b << " " << c;
  }
  // Fewer items than threads still tile; a loop whose times are not all in keeps its parts.
  for (int m : {0, 1, 2}) EXPECT_EQ(split.part(0, m, 2).second, m);
  const auto before = split.part(0, n, 1);
  split.record(0, 0, 1.0);
  split.rebalance();
  EXPECT_EQ(split.part(0, n, 1), before);
}

TEST(TimedSplit, ANewThreadCountStartsEvenAndASlowThreadKeepsAShare) {
  // A thread that takes all the time of its part (a core shared with another process) is given less, never none:
  // it must still be measured. A new thread count splits evenly; back on the old count, its parts are as learnt.
  gp::TimedSplit split;
  split.resize(1, 2);
  for (int round = 0; round < 50; ++round) {
    split.record(0, 0, 1.0);
    split.record(0, 1, 0.0);
    split.rebalance();
  }
  const auto [first, last] = split.part(0, 1000, 0);
  EXPECT_EQ(first, 0);
  EXPECT_GE(last, static_cast<int>(1000 * gp::TimedSplit::kMinShare) - 1);
  EXPECT_LT(last, 100);
  split.resize(1, 4);
  for (int t = 0; t < 4; ++t) EXPECT_EQ(split.part(0, 1000, t), std::make_pair(250 * t, 250 * (t + 1)));
  split.resize(3, 4);  // more loops: the new ones even
  EXPECT_EQ(split.part(2, 100, 3), std::make_pair(75, 100));
  split.resize(1, 1);
  EXPECT_EQ(split.part(0, 1000, 0), std::make_pair(0, 1000));
  split.resize(1, 2);
  EXPECT_EQ(split.part(0, 1000, 0), std::make_pair(first, last));
}

}  // namespace

TEST(AdaptiveThreads, FollowsTheStepTimesWithAMarginAndProbesTheOtherCount) {
  // Times as a loaded machine gives them (two threads 10 ms, one 6 ms), then as an idle one (3 against 6), then
  // within the margin (one thread 4 % faster): the count follows, and comes back when the load goes.
  gp::AdaptiveThreads a(2);
  auto run = [&](double two_ms, double one_ms, int steps) {
    int on_one = 0;
    for (int s = 0; s < steps; ++s) {
      on_one += a.threads() == 1 ? 1 : 0;
      a.record(a.threads() == 1 ? one_ms : two_ms);
    }
    return on_one;
  };
  EXPECT_EQ(a.threads(), 2);
  // 85 steps a phase (not a multiple of the probe interval, so a phase does not end on a probe).
  EXPECT_GE(run(10.0, 6.0, 85), 85 - 2 - 2);  // steps 1-2 on two, then one but for a probe every 30 steps
  EXPECT_EQ(a.threads(), 1);
  EXPECT_LE(run(3.0, 6.0, 85), gp::AdaptiveThreads::kProbeSteps / 2 + 2);  // back on two at the next probe
  EXPECT_EQ(a.threads(), 2);
  EXPECT_LE(run(5.0, 4.8, 85), 3);  // a 4 % gain is noise: two threads stay but for the probes
  gp::AdaptiveThreads single(1), fixed(2, false);
  for (int s = 0; s < 40; ++s) {
    single.record(s % 2 ? 1.0 : 100.0);
    fixed.record(s % 2 ? 1.0 : 100.0);
    EXPECT_EQ(single.threads(), 1);
    EXPECT_EQ(fixed.threads(), 2);
  }
}
