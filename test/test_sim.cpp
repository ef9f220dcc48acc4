// Cloth physics: energy, stretch, collisions, determinism, scene and material validation, sequence files.

#include <fstream>

#include <gtest/gtest.h>

#include "garment_prediction/core/bullet_cloth.h"
#include "garment_prediction/core/cloth_scene.h"
#include "garment_prediction/core/cloth_sequence.h"
#include "garment_prediction/core/error.h"
#include "test_util.h"

namespace {

gp::ClothMaterial cotton() {
  return gp::loadMaterial(gp_test::sourcePath("config/materials.yaml"), "cotton");
}

/// A 1 m x 1 m sheet of n x n vertices pinned along its top edge (y = 2 m), tilted by `tilt_rad` about x.
std::unique_ptr<gp::ClothSolver> hangingSheet(int n, double tilt_rad, int substeps, double air_density) {
  const Eigen::Vector3d down(0.0, -std::cos(tilt_rad), std::sin(tilt_rad));
  gp::TriangleMesh grid = gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(), down);
  gp::SolverConfig config;
  config.substeps = substeps;
  config.air_density_kg_m3 = air_density;
  auto solver = std::make_unique<gp::ClothSolver>(grid, cotton(), config);
  std::vector<int> top;
  for (int i = 0; i < n; ++i) top.push_back(i);
  solver->setPinned(top);
  return solver;
}

TEST(ClothSolver, DampedHangingClothLosesEnergyAndComesToRest) {
  auto solver = hangingSheet(16, 0.8, 20, 1.2);
  const double initial = solver->mechanicalEnergy();
  double previous = initial;
  double rises = 0.0;
  for (int f = 0; f < 600; ++f) {
    solver->step();
    const double e = solver->mechanicalEnergy();
    rises = std::max(rises, e - previous);
    previous = e;
  }
  // Kinetic + potential energy never rises between frames by more than the small elastic exchange of nearly
  // inextensible cloth (measured: at most 4e-6 J, against 0.2 J lost as the tilted sheet swings down).
  EXPECT_LT(rises, 2e-5);
  EXPECT_LT(previous, initial - 0.15) << "the swing must have lost its potential energy (about 0.2 J)";
  EXPECT_LT(solver->velocities().rowwise().norm().maxCoeff(), 0.01) << "still moving after 20 s";
}

TEST(ClothSolver, PinnedSheetUnderGravityStretchesLittle) {
  auto solver = hangingSheet(24, 0.0, 40, 0.0);
  for (int f = 0; f < 150; ++f) solver->step();
  // Measured: 0.5 % at 40 substeps for a 24 x 24 cotton sheet; the bound leaves margin.
  EXPECT_LT(solver->lastStats().max_stretch, 0.02);
  EXPECT_TRUE(solver->positions().allFinite());
}

TEST(ClothSolver, MoreSubstepsConverge) {
  // Halving the step must change the settled sheet less and less (first-order convergence of XPBD small steps).
  std::vector<gp::MatrixX3dR> settled;
  for (int substeps : {10, 20, 40}) {
    auto solver = hangingSheet(12, 0.5, substeps, 1.2);
    for (int f = 0; f < 60; ++f) solver->step();
    settled.push_back(solver->positions());
  }
  const double d1 = (settled[0] - settled[1]).rowwise().norm().mean();
  const double d2 = (settled[1] - settled[2]).rowwise().norm().mean();
  EXPECT_LT(d2, d1);
}

TEST(ClothSolver, MoreStretchIterationsStretchLess) {
  // Accumulating lambda over several sweeps per substep converges the stretch constraints further.
  double strain[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d down(0.0, -1.0, 0.0);
    gp::TriangleMesh grid = gp::makeGrid(24, 24, 1.0, 1.0, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(), down);
    gp::SolverConfig config;
    config.substeps = 10;
    config.stretch_iterations = k == 0 ? 1 : 4;
    config.air_density_kg_m3 = 0.0;
    gp::ClothSolver solver(grid, cotton(), config);
    std::vector<int> top;
    for (int i = 0; i < 24; ++i) top.push_back(i);
    solver.setPinned(top);
    for (int f = 0; f < 60; ++f) solver.step();
    strain[k] = solver.lastStats().max_stretch;
  }
  EXPECT_LT(strain[1], 0.5 * strain[0]);
}

TEST(ClothScene, NothingEndsInsideTheBallOrTheFloor) {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/cloth_ball.yaml"), GP_SOURCE_DIR);
  config.grid_x = config.grid_y = 20;
  gp::ClothScene scene(config);
  for (int f = 0; f < 60; ++f) {
    scene.step();
    ASSERT_LE(scene.solver().lastStats().max_penetration_m, 0.0) << "frame " << f;
  }
  // The sheet came to lie on the ball: its top is near the ball's top plus the thickness.
  const double top = scene.solver().positions().col(1).maxCoeff();
  EXPECT_NEAR(top, 0.6 + scene.solver().material().thickness_m, 0.02);
}

TEST(ClothScene, SameInputGivesBitIdenticalOutput) {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), GP_SOURCE_DIR);
  config.grid_x = config.grid_y = 12;
  gp::ClothScene a(config), b(config);
  for (int f = 0; f < 40; ++f) {
    a.step();
    b.step();
  }
  EXPECT_EQ(a.solver().positions(), b.solver().positions());
  EXPECT_GT((a.solver().positions().col(0).maxCoeff()), 0.5);  // the flag actually flies
}

TEST(ClothScene, InvalidScenesAndMaterialsAreRejectedByName) {
  auto expect = [](const std::string& yaml, const std::string& part) {
    const std::string path = gp_test::tmpPath("bad_scene.yaml");
    std::ofstream(path) << yaml;
    try {
      gp::SceneConfig c = gp::loadScene(path, GP_SOURCE_DIR);
      gp::ClothScene scene(c);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const gp::Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect("kind: flag\nfps: 0\n", "fps must be positive");
  expect("kind: flag\nwind_mean_m_s: [.nan, 0, 0]\n", "wind_mean_m_s");
  expect("kind: flag\nsubsteps: 0\n", "substeps");
  expect("kind: flag\nstretch_iterations: 0\n", "stretch_iterations");
  expect("kind: tent\n", "unknown kind");
  expect("kind: flag\ncolour: red\n", "unknown key 'colour'");
  expect("kind: garment\n", "needs 'garment'");
  expect("kind: flag\nmaterial: velvet\n", "no material preset 'velvet'");

  gp::ClothMaterial m = cotton();
  m.density_kg_m2 = -1.0;
  EXPECT_THROW(gp::validateMaterial(m), gp::InputError);
  gp::SolverConfig s;
  s.frame_dt_s = 0.0;
  EXPECT_THROW(gp::validateSolverConfig(s), gp::InputError);
}

TEST(BulletPeer, FlagStaysOnItsPoleAndFlies) {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), GP_SOURCE_DIR);
  config.grid_x = config.grid_y = 10;
  const gp::BulletRun run = gp::runBulletFlag(config, 10, 30);
  ASSERT_EQ(run.frames.size(), 30u);
  EXPECT_TRUE(run.finite);
  const gp::MatrixX3dR& X = run.frames.back();
  for (int j = 0; j < 10; ++j) {
    EXPECT_LT(std::abs(X(j * 10, 0)), 1e-6) << "pole vertex " << j << " moved";
  }
  EXPECT_GT(X.col(0).maxCoeff(), 0.8);  // blown out from the pole
  config.kind = gp::SceneKind::kClothBall;
  EXPECT_THROW(gp::runBulletFlag(config, 10, 1), gp::InputError);
}

TEST(ClothSequence, RoundTripAndValidation) {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), GP_SOURCE_DIR);
  config.grid_x = config.grid_y = 8;
  gp::ClothScene scene(config);
  gp::ClothSequence seq;
  seq.scene = config.name;
  seq.fps = 30;
  seq.rest.V = scene.solver().positions();
  seq.rest.F = scene.solver().faces();
  for (int f = 0; f < 5; ++f) {
    scene.step();
    seq.frames.push_back(scene.solver().positions().cast<float>());
  }
  const std::string path = gp_test::tmpPath("seq.h5");
  gp::saveSequence(seq, path);
  const gp::ClothSequence r = gp::loadSequence(path);
  EXPECT_EQ(r.scene, "flag");
  ASSERT_EQ(r.frames.size(), 5u);
  EXPECT_EQ(r.frames[4], seq.frames[4]);
  EXPECT_EQ(r.rest.F, seq.rest.F);
  seq.frames[2].resize(3, 3);
  EXPECT_THROW(gp::saveSequence(seq, gp_test::tmpPath("bad_seq.h5")), gp::InputError);
  EXPECT_THROW(gp::loadSequence(gp_test::sourcePath("models/mannequin.h5")), gp::FileError);
}

}  // namespace
