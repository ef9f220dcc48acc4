// Cloth physics: energy, stretch, collisions, determinism, scene and material validation, sequence files.

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <numeric>

#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/mesh/mesh_processing.h"

#include "garment_prediction/bench/bullet_cloth.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/motion/motion_variation.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/garment/garment_generator.h"
#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/physics/mesh_collider.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/physics/primitive_collider.h"
#include "garment_prediction/core/physics/sequence_distance.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "test_util.h"

namespace {

gp::ClothMaterial cotton() {
  return gp::loadMaterial(gp_test::sourcePath("config/materials.yaml"), "cotton");
}

/// A 1 m x 1 m sheet of n x n vertices pinned along its top edge (y = 2 m), tilted by `tilt_rad` about x.
std::unique_ptr<gp::ClothSolver> hangingSheet(int n, double tilt_rad, int substeps, double air_density,
                                              bool long_range_attachments = true) {
  const Eigen::Vector3d down(0.0, -std::cos(tilt_rad), std::sin(tilt_rad));
  gp::TriangleMesh grid = gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(), down);
  gp::SolverConfig config;
  config.substeps = substeps;
  config.air_density_kg_m3 = air_density;
  config.xpbd.long_range_attachments = long_range_attachments;
  auto solver = std::make_unique<gp::ClothSolver>(grid, cotton(), config);
  std::vector<int> top;
  for (int i = 0; i < n; ++i) top.push_back(i);
  solver->setPinned(top);
  return solver;
}

/// The long-sleeve scene (CMU 01_01 on the mannequin) with a coarse shirt of about 800 vertices, at the setting
/// the tests below were measured with: XPBD at 20 substeps x 4 sweeps, no hold after the ramp, arms as captured
/// (the scene file's own is the truth's: VBD with self-collision, config/scenes/long_sleeves.yaml).
gp::SceneConfig coarseShirtScene() {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/long_sleeves.yaml"), GP_SOURCE_DIR);
  config.solver.method = gp::SolverMethod::kXpbd;
  config.solver.substeps = 20;
  config.solver.stretch_iterations = 4;
  config.solver.vbd = gp::VbdConfig();
  config.settle_s = 0.0;
  config.arm_clearance_m = 0.0;
  config.garment_path = gp_test::tmpPath("coarse_shirt.obj");
  // The shipped shirt remeshed to about 800 vertices. Not makeGarment: CGAL's surface mesher orders its work by
  // object addresses, so the mesh it makes depends on what the process allocated before (three different shirts
  // after three different earlier tests); isotropic remeshing of a Surface_mesh works on indices.
  static const bool written = [&] {
    gp::saveObj(gp::remeshToVertexCount(gp_test::garment("long_sleeves"), 800, 5), config.garment_path);
    return true;
  }();
  (void)written;
  return config;
}

/// The coarse shirt scene run by VBD held where pinched, at substeps x iterations, on one fixed thread.
gp::SceneConfig heldVbdShirtScene(int substeps, int iterations) {
  gp::SceneConfig config = coarseShirtScene();
  config.solver.method = gp::SolverMethod::kVbd;
  config.solver.substeps = substeps;
  config.solver.stretch_iterations = iterations;
  config.solver.vbd.hold_pinched = true;
  config.solver.threads = 1;
  config.solver.adapt_threads = false;
  return config;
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
  // inextensible cloth (measured: at most 4.3e-5 J, against 0.2 J lost as the tilted sheet swings down).
  EXPECT_LT(rises, 2e-4);
  EXPECT_LT(previous, initial - 0.15) << "the swing must have lost its potential energy (about 0.2 J)";
  EXPECT_LT(solver->velocities().rowwise().norm().maxCoeff(), 0.01) << "still moving after 20 s";
}

TEST(ClothSolver, PinnedSheetUnderGravityStretchesLittle) {
  auto solver = hangingSheet(24, 0.0, 40, 0.0);
  for (int f = 0; f < 150; ++f) solver->step();
  // Measured: 0.0 % at 40 substeps for a 24 x 24 cotton sheet (0.5 % without the long-range attachments).
  EXPECT_LT(solver->lastStats().max_stretch, 0.02);
  EXPECT_TRUE(solver->positions().allFinite());
}

TEST(ClothSolver, ItsResultDoesNotDependOnTheMeshsVertexOrder) {
  // The solver numbers the vertices its own way (along a space-filling curve): the same sheet given in a shuffled
  // order must give the same motion, every figure in the caller's order (pins, a tracking window, a reset).
  const int n = 10;
  const gp::TriangleMesh grid = gp::makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d(0.0, -0.6, 0.8));
  std::vector<int> to(grid.V.rows());  // vertex i of the grid is vertex to[i] of the shuffled copy
  std::iota(to.begin(), to.end(), 0);
  std::shuffle(to.begin(), to.end(), std::mt19937(7));
  gp::TriangleMesh shuffled = grid;
  for (int i = 0; i < grid.V.rows(); ++i) shuffled.V.row(to[i]) = grid.V.row(i);
  for (int f = 0; f < grid.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) shuffled.F(f, k) = to[grid.F(f, k)];
  }
  for (const bool self : {false, true}) {
    const gp::SolverMethod method = self ? gp::SolverMethod::kVbd : gp::SolverMethod::kXpbd;
    gp::SolverConfig config;
    config.method = method;
    config.substeps = 4;
    config.stretch_iterations = 5;
    config.vbd.self_collision = self;
    gp::ClothSolver a(grid, cotton(), config), b(shuffled, cotton(), config);
    // A ball the sheet swings into: contact, and with VBD the sheet's folds against themselves.
    gp::SphereCollider ball;
    ball.center_m = Eigen::Vector3d(0.5, 1.4, 0.25);
    ball.radius_m = 0.2;
    a.setSpheres({ball});
    b.setSpheres({ball});
    std::vector<int> pins_a, pins_b;
    for (int i = 0; i < n; ++i) pins_a.push_back(i), pins_b.push_back(to[i]);
    a.setPinned(pins_a);
    b.setPinned(pins_b);
    EXPECT_EQ(b.pinned(), pins_b);
    a.setTracking({{{n * n - 1, n * n - 2}, {1.0, 1.0}}});
    b.setTracking({{{to[n * n - 1], to[n * n - 2]}, {1.0, 1.0}}});
    const auto shuffledOf = [&](const gp::MatrixX3dR& X) {
      gp::MatrixX3dR Y(X.rows(), 3);
      for (int i = 0; i < X.rows(); ++i) Y.row(to[i]) = X.row(i);
      return Y;
    };
    for (int frame = 0; frame < 40; ++frame) {
      if (frame == 20) {  // a reset to a moved sheet, and the tracked corner pulled aside
        const gp::MatrixX3dR moved = a.positions().array() + 0.01;
        a.reset(moved);
        b.reset(shuffledOf(moved));
      }
      const gp::MatrixX3dR target = a.trackedAverages().array() + 0.002;
      a.setTrackingTargets(target);
      b.setTrackingTargets(target);
      a.step();
      b.step();
      const gp::StepStats &sa = a.lastStats(), &sb = b.lastStats();
      ASSERT_EQ(sa.max_stretch, sb.max_stretch) << "frame " << frame;
      ASSERT_EQ(sa.p99_stretch, sb.p99_stretch) << "frame " << frame;
      ASSERT_EQ(sa.max_penetration_m, sb.max_penetration_m) << "frame " << frame;
      ASSERT_EQ(sa.num_inside, sb.num_inside) << "frame " << frame;
      ASSERT_EQ(sa.num_self_pairs, sb.num_self_pairs) << "frame " << frame;
    }
    if (self) EXPECT_GT(a.lastStats().num_self_pairs, 0) << "the sheet must have met itself";
    EXPECT_TRUE(b.positions() == shuffledOf(a.positions())) << gp::solverMethodName(method);
    EXPECT_TRUE(b.velocities() == shuffledOf(a.velocities())) << gp::solverMethodName(method);
    EXPECT_TRUE(b.faces() == shuffled.F);
    EXPECT_GT((a.positions() - grid.V).rowwise().norm().maxCoeff(), 0.1) << "the sheet must have swung";
  }
}

TEST(ClothSolver, MoreSubstepsConverge) {
  // Halving the step must halve the change of the settled sheet (first-order convergence of XPBD small steps).
  std::vector<gp::MatrixX3dR> settled;
  for (int substeps : {10, 20, 40, 80}) {
    auto solver = hangingSheet(12, 0.5, substeps, 1.2);
    for (int f = 0; f < 60; ++f) solver->step();
    settled.push_back(solver->positions());
  }
  const double d1 = (settled[0] - settled[1]).rowwise().norm().mean();
  const double d2 = (settled[1] - settled[2]).rowwise().norm().mean();
  const double d3 = (settled[2] - settled[3]).rowwise().norm().mean();
  // First order: each halving halves the change (measured 0.56, 0.52). A method that merely improves a little
  // (ratio near 1), or one that stopped converging, fails; so would a second-order one (0.25), which would be news.
  EXPECT_GT(d2 / d1, 0.4);
  EXPECT_LT(d2 / d1, 0.65);
  EXPECT_GT(d3 / d2, 0.4);
  EXPECT_LT(d3 / d2, 0.65);
}

TEST(ClothSolver, MoreStretchIterationsStretchLess) {
  // Accumulating lambda over several sweeps per substep converges the stretch constraints further. The sheet
  // draped on the ball has no pins, so no long-range attachment hides the sweeps' effect. Measured at 10
  // substeps: mean strain 1.0 % with one sweep, 0.36 % with four.
  double strain[2];
  for (int k = 0; k < 2; ++k) {
    gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/cloth_ball.yaml"), GP_SOURCE_DIR);
    config.grid_x = config.grid_y = 24;
    config.solver.substeps = 10;
    config.solver.stretch_iterations = k == 0 ? 1 : 4;
    gp::ClothScene scene(config);
    for (int f = 0; f < 60; ++f) scene.step();
    strain[k] = scene.solver().lastStats().mean_stretch;
  }
  EXPECT_LT(strain[1], 0.5 * strain[0]);
}

TEST(ClothSolver, LongRangeAttachmentsHoldAHighResolutionSheet) {
  // A 100 x 100 sheet hanging from its top edge at 10 substeps of one sweep: without the attachments to the
  // pins, Gauss-Seidel carries the support down about an edge per sweep and the sheet sags like rubber.
  double bottom[2], p99[2];
  for (const bool attached : {true, false}) {
    auto solver = hangingSheet(100, 0.0, 10, 0.0, attached);
    for (int f = 0; f < 30; ++f) solver->step();
    bottom[attached] = solver->positions().col(1).minCoeff();
    p99[attached] = solver->lastStats().p99_stretch;
  }
  // The README quotes this line.
  std::printf("hanging 100 x 100 sheet, 10 substeps: bottom at %.3f m, p99 strain %.1f %% with the attachments; "
              "bottom at %.3f m, p99 strain %.0f %% without\n", bottom[1], 100 * p99[1], bottom[0], 100 * p99[0]);
  // Inextensible, the 1 m sheet hangs to y = 1 m. Without the attachments it stretches far below (or tangles).
  EXPECT_NEAR(bottom[1], 1.0, 0.01);
  EXPECT_LT(p99[1], 0.01);
  EXPECT_GT(p99[0], 0.3) << "the switch does not turn the attachments off, or they never mattered";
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

TEST(ClothScene, GarmentStaysFiniteAndBoundedThroughTenThousandFramesOfCmuWalk) {
  // A coarse long-sleeve shirt (the shipped one remeshed to 801 vertices) on the mannequin through 10,000 frames
  // (333 s, CMU 01_01 played back and forth) at 10 substeps x 4 stretch sweeps. Measured: worst edge strain 0.94,
  // worst per-frame mean strain 4.2 % (-march=native on this machine), the same alone, after other tests and with a
  // core busy; the bounds are about 1.2-1.5 times that.
  gp::SceneConfig config = coarseShirtScene();
  config.solver.substeps = 10;
  config.solver.stretch_iterations = 4;
  gp::ClothScene scene(config);
  double worst_max = 0.0, worst_mean = 0.0;
  for (int f = 0; f < 10000; ++f) {
    scene.step();
    const gp::StepStats& s = scene.solver().lastStats();
    ASSERT_TRUE(std::isfinite(s.max_stretch)) << "frame " << f;
    worst_max = std::max(worst_max, s.max_stretch);
    worst_mean = std::max(worst_mean, s.mean_stretch);
  }
  EXPECT_TRUE(scene.solver().positions().allFinite());
  // The README quotes this line.
  std::printf("coarse shirt, 10,000 frames of CMU 01_01: worst edge strain %.2f, worst per-frame mean strain %.1f %%\n",
              worst_max, 100 * worst_mean);
  EXPECT_LT(worst_max, 1.5);
  EXPECT_LT(worst_mean, 0.06);
  // The shirt is still on the body: its centre (about 25 cm above the pelvis at rest) within 35 cm of it.
  const Eigen::Vector3d centre = scene.solver().positions().colwise().mean().transpose();
  const Eigen::Vector3d pelvis = scene.body()->skeleton(*scene.bodyPose()).jointPosition(0);
  EXPECT_LT((centre - pelvis).norm(), 0.35) << "centre " << centre.transpose() << " pelvis " << pelvis.transpose();
}

TEST(ClothScene, SameInputGivesBitIdenticalOutput) {
  gp::SceneConfig config = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), GP_SOURCE_DIR);
  config.grid_x = config.grid_y = 12;
  gp::ClothScene a(config), b(config);
  gp::SceneConfig one_thread = config;
  one_thread.solver.threads = 1;
  gp::ClothScene c(one_thread);
  for (int f = 0; f < 40; ++f) {
    a.step();
    b.step();
    c.step();
  }
  EXPECT_EQ(a.solver().positions(), b.solver().positions());
  EXPECT_EQ(a.solver().positions(), c.solver().positions()) << "the thread count changed the result";
  EXPECT_GT((a.solver().positions().col(0).maxCoeff()), 0.5);  // the flag actually flies
}

TEST(ClothScene, ItsYamlReadsBackIntoTheSameRunOverridesIncluded) {
  // Sequence files store sceneToYaml of the run's scene. The overrides gp simulate and gp dataset apply (motion,
  // body shape, the procedural motion's parameters, solver and settings) must come back from it, or a rerun from
  // the file simulates something else: the file's text was stored before, naming CMU 01_01 for a run of 01_03.
  gp::SceneConfig garment = coarseShirtScene();
  garment.motion = "procedural:random";
  garment.procedural.seed = 7;
  garment.procedural.intensity = 0.8;
  garment.procedural.cycle_s = 0.9;
  gp::Betas betas = gp::Betas::Zero();
  betas[0] = 1.0;
  betas[1] = -0.5;
  garment.betas = betas;
  garment.solver.substeps = 3;
  garment.solver.stretch_iterations = 2;
  garment.ramp_s = 0.1;
  garment.motion_start_s = 0.4;
  garment.motion_speed = 1.3;
  garment.motion_mirrored = true;
  gp::SceneConfig flag = gp::loadScene(gp_test::sourcePath("config/scenes/flag.yaml"), GP_SOURCE_DIR);
  flag.grid_x = 9;
  flag.grid_y = 7;
  flag.seed = 3;
  flag.wind_mean_m_s = Eigen::Vector3d(4.0, 1.0, 2.0);
  flag.solver.method = gp::SolverMethod::kVbd;
  flag.solver.vbd.chebyshev_rho = 0.7;
  flag.solver.vbd.coarse_correction = false;
  flag.solver.vbd.anderson_window = 3;
  flag.solver.newton.contact_stiffness_n_m = 3500.0;
  flag.solver.frame_dt_s = 1.0 / 24.0;
  for (const gp::SceneConfig& config : {garment, flag}) {
    const std::string path = gp_test::tmpPath("scene_" + config.name + "_recorded.yaml");
    std::ofstream(path) << gp::sceneToYaml(config);
    const gp::SceneConfig reread = gp::loadScene(path, "/nonexistent");  // every path in it is absolute
    gp::ClothScene a(config), b(reread);
    for (int f = 0; f < 12; ++f) {
      a.step();
      b.step();
    }
    EXPECT_EQ(a.solver().positions(), b.solver().positions()) << config.name << ":\n" << gp::sceneToYaml(config);
    EXPECT_EQ(gp::sceneToYaml(reread), gp::sceneToYaml(config));
  }
}

TEST(ClothScene, SolverKeysOfBeforeThePerMethodSettingsAreReadIntoEveryMethodThatHasThem) {
  // Sequence files written before the solver had one Config per method store its settings as flat keys, one value
  // for every method that used it; they must load (and so re-simulate) as they did. A method's own map, later in
  // the file, overrides them.
  const std::string path = gp_test::tmpPath("scene_flat_solver_keys.yaml");
  std::ofstream(path) << "kind: flag\nsolver: vbd\nchebyshev_rho: 0.7\ncontact_stiffness_n_m: 3000\n"
                         "coarse_correction: false\nanderson_window: 3\nhold_pinched: true\n"
                         "long_range_attachments: false\nnewton: {hold_pinched: false}\n";
  const gp::SolverConfig s = gp::loadScene(path, GP_SOURCE_DIR).solver;
  EXPECT_EQ(s.method, gp::SolverMethod::kVbd);
  EXPECT_EQ(s.projective.chebyshev_rho, 0.7);
  EXPECT_EQ(s.vbd.chebyshev_rho, 0.7);
  EXPECT_EQ(s.projective.contact_stiffness_n_m, 3000.0);
  EXPECT_EQ(s.vbd.contact_stiffness_n_m, 3000.0);
  EXPECT_EQ(s.newton.contact_stiffness_n_m, 3000.0);
  EXPECT_FALSE(s.vbd.coarse_correction);
  EXPECT_EQ(s.vbd.anderson_window, 3);
  EXPECT_TRUE(s.vbd.hold_pinched);
  EXPECT_FALSE(s.newton.hold_pinched) << "the newton map read after the flat key";
  EXPECT_FALSE(s.xpbd.long_range_attachments);
  EXPECT_TRUE(gp::holdsPinched(s));
  std::ofstream(path) << "kind: flag\nvbd: {sweeps: 3}\n";
  try {
    gp::loadScene(path, GP_SOURCE_DIR);
    ADD_FAILURE() << "an unknown setting of a method was accepted";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown key 'vbd.sweeps'"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "kind: flag\nprojective: 0.5\n";
  EXPECT_THROW(gp::loadScene(path, GP_SOURCE_DIR), gp::FileError);
}

/// The coarse shirt on seeded random motion after a 0.1 s ramp (3 frames): the scene the motion-window tests shift.
gp::SceneConfig randomMotionShirtScene() {
  gp::SceneConfig c = coarseShirtScene();
  c.motion = "procedural:random";
  c.procedural.seed = 3;
  c.ramp_s = 0.1;
  return c;
}

TEST(ClothScene, MotionStartPlaysTheMotionFromThatTime) {
  // A later window of one capture: after the ramp, the scene started 0.5 s into the motion poses the body as the
  // scene started at 0 does 0.5 s (15 frames) later; a start past the motion's end is refused by name.
  const gp::SceneConfig from0 = randomMotionShirtScene();
  gp::SceneConfig later = from0;
  later.motion_start_s = 0.5;
  gp::ClothScene a(from0), b(later);
  const int ramp_frames = 3, shift = 15;
  for (int f = 0; f < ramp_frames + shift + 4; ++f) a.step();
  for (int f = 0; f < ramp_frames + 4; ++f) b.step();
  ASSERT_EQ(a.frame() - b.frame(), shift);
  EXPECT_LT((a.bodyPose()->pose_rad - b.bodyPose()->pose_rad).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((a.bodyPose()->trans_m - b.bodyPose()->trans_m).norm(), 1e-9);
  gp::ClothScene c(from0);  // the offset is what moved it: unshifted frames differ
  for (int f = 0; f < ramp_frames + 4; ++f) c.step();
  EXPECT_GT((c.bodyPose()->pose_rad - b.bodyPose()->pose_rad).cwiseAbs().maxCoeff(), 1e-3);
  gp::SceneConfig past = from0;
  past.motion_start_s = 1000.0;
  try {
    gp::ClothScene d(past);
    ADD_FAILURE() << "a start past the motion's end was accepted";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("motion_start_s"), std::string::npos) << e.what();
  }
}

TEST(ClothScene, AMirroredFasterMotionPlaysTheMirrorImageOfTheSourceAtItsSpeed) {
  // The dataset's variations of a capture: from 0.5 s, twice as fast and mirrored, motion frame k of the scene is
  // the mirror image of the plain scene's motion frame 15 + 2k. A speed applied before the start (or the start
  // scaled by it) would shift the window; a mirror of the wrong axes would not be mirroredPose.
  const gp::SceneConfig plain = randomMotionShirtScene();
  gp::SceneConfig varied = plain;
  varied.motion_start_s = 0.5;
  varied.motion_speed = 2.0;
  varied.motion_mirrored = true;
  gp::ClothScene a(plain), b(varied);
  const int ramp_frames = 3;
  for (int f = 0; f < ramp_frames; ++f) {
    a.step();
    b.step();
  }
  for (int k = 1; k <= 4; ++k) {
    b.step();
    while (a.frame() < ramp_frames + 15 + 2 * k) a.step();
    const gp::SmplPose expected = gp::mirroredPose(*a.bodyPose());
    EXPECT_LT((b.bodyPose()->pose_rad - expected.pose_rad).cwiseAbs().maxCoeff(), 1e-9) << "motion frame " << k;
    EXPECT_LT((b.bodyPose()->trans_m - expected.trans_m).norm(), 1e-9) << "motion frame " << k;
  }
  gp::SceneConfig too_fast = plain;
  too_fast.motion_speed = 10.0;
  const std::string path = gp_test::tmpPath("scene_too_fast.yaml");
  std::ofstream(path) << gp::sceneToYaml(too_fast);
  try {
    gp::loadScene(path, GP_SOURCE_DIR);
    ADD_FAILURE() << "a motion speed of 10 was accepted";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("motion_speed"), std::string::npos) << e.what();
  }
}

TEST(ClothScene, ThreadCountDoesNotChangeAGarmentOnTheBody) {
  // With a body the contacts are solved per half too, and the candidates are chosen on several threads: the scene
  // (mannequin, analytic collider) and a bare solver on the mannequin's mesh (CGAL collider) must not depend on
  // the thread count. A race or a split that reads the other half's contacts shows up as a bit difference.
  // The adaptive count (which runs step 3 on one thread, then whichever count was faster, probing the other)
  // must not either.
  gp::SceneConfig two = coarseShirtScene(), one = two, adaptive = two;
  two.solver.threads = 2;
  two.solver.adapt_threads = false;
  one.solver.threads = 1;
  adaptive.solver.adapt_threads = true;
  gp::ClothScene a(two), b(one), c(adaptive);
  int switches = 0;
  for (int f = 0; f < 40; ++f) {
    a.step();
    b.step();
    const int before = c.solver().threadsInUse();
    c.step();
    switches += c.solver().threadsInUse() != before ? 1 : 0;
    ASSERT_EQ(a.solver().threadsInUse(), 2);
  }
  EXPECT_EQ(a.solver().positions(), b.solver().positions());
  EXPECT_EQ(a.solver().positions(), c.solver().positions());
  EXPECT_GE(switches, 1);
  EXPECT_GT((a.solver().positions() - gp::loadMesh(two.garment_path).V).rowwise().norm().maxCoeff(), 0.01);

  auto model = std::make_shared<gp::BodyModel>(gp::loadBodyModel(two.body_model_path));
  gp::SmplBody body(model);
  const gp::TriangleMesh shirt = gp::loadMesh(two.garment_path);
  gp::MatrixX3dR out[2];
  for (const int threads : {1, 2}) {
    gp::SolverConfig config;
    config.substeps = 10;
    config.threads = threads;
    config.adapt_threads = false;
    gp::ClothSolver solver(shirt, cotton(), config);
    auto collider = std::make_shared<gp::MeshBodyCollider>(gp::TriangleMesh{body.restVertices(), model->faces},
                                                          body.weights());
    int frame = 0;
    solver.setBody(collider, [&](double u) {
      gp::SmplPose pose;  // the arms come down from the T-pose over 20 frames and press the sleeves on the body
      const double k = std::min(1.0, (frame + u) / 20.0);
      pose.pose_rad[3 * 16 + 2] = -1.2 * k;
      pose.pose_rad[3 * 17 + 2] = 1.2 * k;
      return body.skeleton(pose).skinning;
    });
    for (frame = 0; frame < 25; ++frame) solver.step();
    out[threads - 1] = solver.positions();
    EXPECT_TRUE(out[threads - 1].allFinite());
  }
  EXPECT_EQ(out[0], out[1]) << "the thread count changed the result with the mesh collider";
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
  // The keys sceneToYaml writes beyond the shipped scenes' (the run's overrides).
  expect("kind: flag\nbetas: [1, 2, 3]\n", "'betas' must be a list of 10 numbers");
  expect("kind: flag\nmotion_start_s: -1\n", "motion_start_s must be non-negative");
  expect("kind: flag\nprocedural: {seed: 1, tempo: 2}\n", "unknown key 'procedural.tempo'");
  expect("kind: flag\nprocedural: {cycle_s: 0}\n", "'procedural' fps, durations and rates must be positive");
  expect("kind: flag\nprocedural: {intensity: -1}\n", "'procedural.intensity' must be >= 0");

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

TEST(SequenceDistance, CountsFromTheFirstFrameAskedInMillimetres) {
  // 100 vertices, 4 frames; b is a moved 2 mm along x from frame 1 on, and one vertex 102 mm in frame 3. From frame
  // 2: 2 frames, mean (199 x 2 + 102) / 200 = 2.5 mm, the 99th percentile 2 mm (the one far vertex is the top
  // 0.5 %), the worst frame's mean 3 mm. Counted from frame 0 or in metres, or the percentile over the frames'
  // means, the figures differ.
  gp::ClothSequence a;
  a.rest.V = gp::MatrixX3dR::Zero(100, 3);
  for (int t = 0; t < 4; ++t) a.frames.push_back(gp::MatrixX3fR::Random(100, 3));
  gp::ClothSequence b = a;
  for (int t = 1; t < 4; ++t) b.frames[t].col(0).array() += 0.002f;
  b.frames[3](7, 0) -= 0.002f;
  b.frames[3](7, 1) = a.frames[3](7, 1) + 0.102f;
  const gp::SequenceDistance d = gp::sequenceDistance(a, b, 2);
  EXPECT_EQ(d.frames, 2);
  EXPECT_NEAR(d.mean_mm, 2.5, 1e-3);
  EXPECT_NEAR(d.p99_mm, 2.0, 1e-3);
  EXPECT_NEAR(d.worst_frame_mm, 3.0, 1e-3);
  ASSERT_EQ(d.frame_mean_mm.size(), 2u);
  EXPECT_NEAR(d.frame_mean_mm[0], 2.0, 1e-3);
  EXPECT_NEAR(gp::sequenceDistance(a, b, 0).frame_mean_mm[0], 0.0, 1e-9);
  EXPECT_THROW(gp::sequenceDistance(a, b, 4), gp::InputError);
  gp::ClothSequence fewer = b;
  fewer.rest.V = gp::MatrixX3dR::Zero(99, 3);
  EXPECT_THROW(gp::sequenceDistance(a, fewer, 0), gp::InputError);
}

TEST(SequenceDistance, AlignsTheRunsByTheirPosesAndComparesInThePelvisFrame) {
  // b is a's motion from a's frame 2 on, two frames earlier in b, with the whole body turned 90 degrees about y and
  // moved 1 m. In the pelvis frame the runs agree to float precision; in the world they are metres apart; with the
  // root's rotation taken the wrong way round (R instead of its transpose) they would be apart by the turn.
  gp::ClothSequence a;
  a.rest.V = gp::MatrixX3dR::Zero(50, 3);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (int t = 0; t < 6; ++t) {
    a.frames.push_back(gp::MatrixX3fR::Random(50, 3));
    gp::SmplPose p;
    p.pose_rad(3) = 0.1 * t;  // a hip bending further each frame: the pose that tells the frames apart
    a.poses.push_back(p);
  }
  gp::ClothSequence b;
  b.rest = a.rest;
  for (int t = 2; t < 6; ++t) {
    gp::SmplPose p = a.poses[t];
    p.pose_rad.head<3>() = Eigen::Vector3d(0, M_PI / 2, 0);
    p.trans_m = Eigen::Vector3d(1, 0, 0);
    const Eigen::MatrixX3d moved = (a.frames[t].cast<double>() * turn.transpose()).rowwise() + p.trans_m.transpose();
    b.frames.push_back(moved.cast<float>());
    b.poses.push_back(p);
  }
  double gap = -1.0;
  EXPECT_EQ(gp::frameShowingPose(a, b.poses[1], &gap), 3);
  a.first_motion_frame = 4;  // a pre-roll's frames are not motion, even where they hold its first pose
  EXPECT_EQ(gp::frameShowingPose(a, b.poses[1]), 4);
  a.first_motion_frame = 0;
  EXPECT_EQ(gap, 0.0);  // the root's turn is where the body faces, not its pose
  gp::SequenceAlignment align;
  align.a_first = 3;
  align.b_first = 1;
  align.in_pelvis_frame = true;
  const gp::SequenceDistance d = gp::sequenceDistance(a, b, align);
  EXPECT_EQ(d.frames, 3);
  EXPECT_LT(d.worst_frame_mm, 1e-3);
  align.frames = 2;
  EXPECT_EQ(gp::sequenceDistance(a, b, align).frames, 2);
  align.in_pelvis_frame = false;
  EXPECT_GT(gp::sequenceDistance(a, b, align).mean_mm, 500.0);
  align.in_pelvis_frame = true;
  align.b_first = 0;  // one frame off
  EXPECT_GT(gp::sequenceDistance(a, b, align).mean_mm, 100.0);
  gp::ClothSequence no_poses = b;
  no_poses.poses.clear();
  EXPECT_THROW(gp::sequenceDistance(a, no_poses, align), gp::InputError);
  EXPECT_THROW(gp::frameShowingPose(no_poses, a.poses[0]), gp::InputError);
}

}  // namespace

TEST(ClothScene, AQualityChangeMidRunKeepsTheStateAndActsOnlyAfter) {
  // gp simulate --refine-from compares a run with itself continued at another quality: the change must keep every
  // piece of state (positions, velocities, VBD's lagged contact forces; re-setting the same quality changes no
  // bit) and act from the next frame on (not before, and not ignored).
  const gp::SceneConfig config = heldVbdShirtScene(2, 5);
  const auto run = [&](int at, int substeps, int iterations) {
    gp::ClothScene scene(config);
    std::vector<gp::MatrixX3dR> frames;
    for (int f = 0; f < 8; ++f) {
      if (f == at) scene.solver().setQuality(substeps, iterations);
      scene.step();
      frames.push_back(scene.solver().positions());
    }
    return frames;
  };
  const auto plain = run(-1, 0, 0);
  const auto same = run(4, 2, 5);
  const auto finer = run(4, 4, 5);
  for (int f = 0; f < 8; ++f) EXPECT_TRUE(same[f] == plain[f]) << "frame " << f << " changed by re-setting the quality";
  for (int f = 0; f < 4; ++f) EXPECT_TRUE(finer[f] == plain[f]) << "frame " << f << " changed before the change";
  EXPECT_GT((finer[4] - plain[4]).rowwise().norm().maxCoeff(), 1e-6) << "the finer step was not taken";
  gp::ClothScene scene(config);
  EXPECT_THROW(scene.solver().setQuality(0, 5), gp::InputError);
  EXPECT_THROW(scene.solver().setQuality(2, 0), gp::InputError);
  EXPECT_EQ(scene.solver().config().substeps, 2) << "a refused quality changes nothing";
}

TEST(ClothScene, VbdSweepsOnAGarmentConvergeInsteadOfCyclingAcrossContactPlanes) {
  // The coarse shirt on CMU 01_01 with 100 plain sweeps per substep (no coarse level, no acceleration): the largest
  // move in the last sweep, a frame's residual, must have died out. Fails if a vertex's local step linearises the
  // contact penalty on the side of its plane it is on (the free step then takes it inside, the in-contact step back
  // towards the plane): median over the 30 frames 0.057 mm so, 0.026 mm solved by pieces when this test was written;
  // 0.038 and 0.047 mm today on two body models whose joints differ by 1e-12 m (the figure is that chaotic, so the
  // bound sits between it and the wrong linearisation's). (With friction taking the penetration's current force it
  // cycled: 0.52 against 0.03 mm; the lagged force removed most of that.)
  gp::SceneConfig config = heldVbdShirtScene(4, 100);
  config.solver.vbd.coarse_correction = false;
  config.solver.vbd.chebyshev_rho = 0.0;
  config.solver.vbd.anderson_window = 0;
  gp::ClothScene scene(config);
  std::vector<double> residual_mm;
  for (int f = 0; f < 30; ++f) {
    scene.step();
    residual_mm.push_back(1e3 * scene.solver().lastStats().residual_m);
  }
  std::nth_element(residual_mm.begin(), residual_mm.begin() + 15, residual_mm.end());
  std::printf("coarse shirt, 100 plain VBD sweeps: median last-sweep residual %.3f mm\n", residual_mm[15]);
  EXPECT_LT(residual_mm[15], 0.052) << "median residual [mm]";
}
