// The datasets: the garment plan (splits, windows, the body shapes, a user's motion), the solver setting a dataset
// keeps and the scene it gives, and the GCN samples' validation error on the original garment.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/dataset/gcn_dataset.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/solver_config_yaml.h"
#include "garment_prediction/core/util/error.h"
#include "gcn_fixtures.h"
#include "test_util.h"

using gp::MatrixX3fR;

TEST(GarmentDataset, ThePlanRoundTripsAndKeepsItsSplitsAndWindowsApart) {
  const gp::GarmentDatasetConfig config;
  const std::vector<gp::DatasetSequenceSpec> plan = gp::defaultDatasetPlan(config);
  const std::vector<gp::DatasetSequenceSpec> back = gp::parsePlan(gp::planYaml(plan), "plan");
  ASSERT_EQ(back.size(), plan.size());
  for (size_t i = 0; i < plan.size(); ++i) {
    EXPECT_EQ(back[i].name, plan[i].name);
    EXPECT_EQ(back[i].motion, plan[i].motion);
    EXPECT_EQ(back[i].motion_start_s, plan[i].motion_start_s) << plan[i].name;
    EXPECT_EQ(back[i].joint_map, plan[i].joint_map) << plan[i].name;
    EXPECT_EQ(back[i].motion_speed, plan[i].motion_speed) << plan[i].name;
    EXPECT_EQ(back[i].mirrored, plan[i].mirrored) << plan[i].name;
    EXPECT_EQ(back[i].validation, plan[i].validation);
    EXPECT_EQ(back[i].betas, plan[i].betas);
    EXPECT_EQ(back[i].procedural.seed, plan[i].procedural.seed);
  }
  // Split by sequence: no validation motion (file or seed, and window) is trained on; windows of one capture played
  // alike (speed, mirror) do not overlap; a whole capture source (the boxing file) is never trained on.
  const double window_s = config.motion_frames / 30.0;
  auto alike = [](const gp::DatasetSequenceSpec& a, const gp::DatasetSequenceSpec& b) {
    return a.motion == b.motion && a.motion_speed == b.motion_speed && a.mirrored == b.mirrored;
  };
  int windows = 0, mirrored = 0, retimed = 0;
  for (const gp::DatasetSequenceSpec& v : plan) {
    if (!v.validation) {
      EXPECT_EQ(v.motion.find("Boxing_Toes"), std::string::npos) << v.name << " trains on the held-out source";
      mirrored += v.mirrored ? 1 : 0;
      retimed += v.motion_speed != 1.0 ? 1 : 0;
    }
    for (const gp::DatasetSequenceSpec& t : plan) {
      if (v.validation == t.validation || v.motion != t.motion) continue;
      if (v.motion.rfind("procedural:", 0) == 0) {
        EXPECT_NE(v.procedural.seed, t.procedural.seed) << v.name << " is trained on as " << t.name;
      } else {
        EXPECT_GE(std::abs(v.motion_start_s - t.motion_start_s), window_s) << v.name << " overlaps " << t.name;
      }
    }
    if (v.validation || v.motion.rfind("procedural:", 0) == 0) continue;
    for (const gp::DatasetSequenceSpec& t : plan) {
      if (&t == &v || t.validation || !alike(t, v) || t.betas != v.betas) continue;
      EXPECT_GE(std::abs(v.motion_start_s - t.motion_start_s), window_s) << v.name << " overlaps " << t.name;
    }
    if (v.motion_start_s > 0) ++windows;
  }
  // CMU 01_01 from 7 and 14 s, mirrored from 14 s and slower from 7 s on both shapes; from 7 and 14 s in both
  // varied rounds. Mirrored: two windows on both shapes, one in each round; faster or slower: two and one.
  EXPECT_EQ(windows, 12);
  EXPECT_EQ(mirrored, 6);
  EXPECT_EQ(retimed, 6);
  // The varied bodies: one per sequence, all different, inside the stated range on the five betas that vary; the
  // plan file carries them exactly (a resumed dataset must simulate the same body).
  std::set<std::vector<double>> bodies;
  int varied = 0, varied_validation = 0;
  for (const gp::DatasetSequenceSpec& v : plan) {
    if (v.name.find("_varied") == std::string::npos) continue;
    ++varied;
    varied_validation += v.validation ? 1 : 0;
    bodies.insert(std::vector<double>(v.betas.data(), v.betas.data() + gp::kNumBetas));
    for (int k = 0; k < gp::kNumBetas; ++k) {
      if (k == 0 || k == 1 || k == 2 || k == 5 || k == 6) {
        EXPECT_LE(std::abs(v.betas[k]), config.varied_shape_range) << v.name;
      } else {
        EXPECT_EQ(v.betas[k], 0.0) << v.name;
      }
    }
  }
  EXPECT_EQ(varied, 26);
  EXPECT_EQ(varied_validation, 6);
  EXPECT_EQ(bodies.size(), 26u);
  EXPECT_EQ(gp::variedBodyShape(3, 1.0), gp::variedBodyShape(3, 1.0));
  EXPECT_GT(gp::variedBodyShape(3, 1.0).cwiseAbs().maxCoeff(), 0.1);
  // Each BVH is read through its own joint map: the boxing capture's next to the scene's CMU map, the rest the
  // scene's; a path is taken as it is.
  gp::SceneConfig base;
  base.kind = gp::SceneKind::kGarment;
  base.joint_map_path = gp_test::sourcePath("config/joint_maps/cmu.yaml");
  int boxing = 0;
  for (const gp::DatasetSequenceSpec& s : plan) {
    const gp::SceneConfig scene = gp::sceneForSequence(base, s);
    EXPECT_EQ(scene.motion_speed, s.motion_speed) << s.name;
    EXPECT_EQ(scene.motion_mirrored, s.mirrored) << s.name;
    if (s.motion.find("Boxing_Toes") != std::string::npos) {
      ++boxing;
      EXPECT_EQ(scene.joint_map_path, gp_test::sourcePath("config/joint_maps/motion_analysis.yaml")) << s.name;
      EXPECT_TRUE(std::ifstream(scene.joint_map_path).good()) << scene.joint_map_path;
    } else {
      EXPECT_EQ(scene.joint_map_path, base.joint_map_path) << s.name;
    }
  }
  EXPECT_EQ(boxing, 6);
  gp::DatasetSequenceSpec elsewhere = plan.front();
  elsewhere.joint_map = "/somewhere/else.yaml";
  EXPECT_EQ(gp::sceneForSequence(base, elsewhere).joint_map_path, "/somewhere/else.yaml");
  try {
    gp::parsePlan("- {name: a, motion: x.bvh, split: training, betas: [0,0,0,0,0,0,0,0,0,0], motion_start_s: -2}\n",
                  "bad plan");
    ADD_FAILURE() << "a negative start was accepted";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("motion_start_s"), std::string::npos) << e.what();
  }
}

TEST(GarmentDataset, AUsersMotionIsNamedByEverySettingAndBadOnesAreRefused) {
  // gp eval --motion keeps the physics it simulates under this name and reads it back when the name is there: two
  // settings must never share a name (a stale truth would be read for another shape or start), one setting must
  // always give the same.
  const std::string bvh = "/usr/share/assimp/models/BVH/01_03.bvh";
  const gp::DatasetSequenceSpec a = gp::evaluationSequenceSpec(bvh, "", 2.0, 200, {0.3, -0.6}, 1);
  EXPECT_EQ(a.name, gp::evaluationSequenceSpec(bvh, "", 2.0, 200, {0.3, -0.6}, 1).name);
  EXPECT_EQ(a.name.rfind("eval_01_03_", 0), 0u) << a.name;
  EXPECT_TRUE(a.validation);
  EXPECT_DOUBLE_EQ(a.betas[1], -0.6);
  EXPECT_DOUBLE_EQ(a.betas[5], 0.0) << "betas given replace the default shape entirely";
  EXPECT_EQ(gp::evaluationSequenceSpec(bvh, "", 2.0, 200, {}, 1).betas, gp::datasetBodyShape(0));
  std::set<std::string> names = {a.name};
  names.insert(gp::evaluationSequenceSpec(bvh, "", 2.0, 200, {0.3, -0.5}, 1).name);
  names.insert(gp::evaluationSequenceSpec(bvh, "", 2.5, 200, {0.3, -0.6}, 1).name);
  names.insert(gp::evaluationSequenceSpec(bvh, "", 2.0, 201, {0.3, -0.6}, 1).name);
  names.insert(gp::evaluationSequenceSpec(bvh, "motion_analysis.yaml", 2.0, 200, {0.3, -0.6}, 1).name);
  names.insert(gp::evaluationSequenceSpec("procedural:random", "", 2.0, 200, {0.3, -0.6}, 1).name);
  names.insert(gp::evaluationSequenceSpec("procedural:random", "", 2.0, 200, {0.3, -0.6}, 2).name);
  EXPECT_EQ(names.size(), 7u);
  // A BVH's name does not depend on the seed it ignores; a procedural motion's kind and seed are its own.
  EXPECT_EQ(a.name, gp::evaluationSequenceSpec(bvh, "", 2.0, 200, {0.3, -0.6}, 9).name);
  const gp::DatasetSequenceSpec r = gp::evaluationSequenceSpec("procedural:random", "", 0.0, 200, {}, 7);
  EXPECT_EQ(r.procedural.kind, gp::ProceduralKind::kRandom);
  EXPECT_EQ(r.procedural.seed, 7u);
  EXPECT_GE(r.procedural.duration_s, 200 / 30.0);
  auto refused = [&](const std::string& motion, std::vector<double> betas, const std::string& needle) {
    try {
      gp::evaluationSequenceSpec(motion, "", 0.0, 200, betas, 1);
      ADD_FAILURE() << motion << " was accepted";
    } catch (const gp::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused(bvh, {0.0, std::nan("")}, "beta 1");
  refused(bvh, {0.0, 0.0, 9.0}, "beta 2");
  refused(bvh, std::vector<double>(11, 0.0), "11 betas");
  refused("/no/such/motion.bvh", {}, "/no/such/motion.bvh");
  refused("procedural:moonwalk", {}, "moonwalk");
}

TEST(GarmentDataset, ItsSolverSettingRoundTripsAndTheGarmentSceneTakesIt) {
  // A dataset made with VBD must be re-simulated (gp eval's physics_truth, --motion, the drift rollout) with VBD:
  // every field written must be read back into the scene, not left at the scene file's XPBD.
  const std::string dir = gp_test::tmpPath("solver_setting");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string scene = GP_SOURCE_DIR "/config/scenes/long_sleeves.yaml";
  const gp::SceneConfig shipped = gp::loadScene(scene, GP_SOURCE_DIR);
  EXPECT_EQ(gp::loadDatasetScene(dir, scene, GP_SOURCE_DIR).solver.substeps, shipped.solver.substeps)
      << "a dataset without solver.yaml has its scene's setting";
  gp::SolverConfig vbd = shipped.solver;
  vbd.method = gp::SolverMethod::kVbd;
  vbd.substeps = 4;
  vbd.stretch_iterations = 20;
  vbd.vbd.hold_pinched = !shipped.solver.vbd.hold_pinched;
  vbd.vbd.coarse_correction = !shipped.solver.vbd.coarse_correction;
  vbd.vbd.hold_release_stretch = shipped.solver.vbd.hold_release_stretch + 0.25;
  vbd.vbd.untangle_rounds = shipped.solver.vbd.untangle_rounds + 3;
  vbd.vbd.untangle_step_m = 2.0 * shipped.solver.vbd.untangle_step_m;
  std::ofstream(dir + "/solver.yaml") << gp::solverSettingYaml(vbd);
  const gp::SolverConfig read = gp::loadDatasetScene(dir, scene, GP_SOURCE_DIR).solver;
  EXPECT_EQ(read.method, gp::SolverMethod::kVbd);
  EXPECT_EQ(read.substeps, 4);
  EXPECT_EQ(read.stretch_iterations, 20);
  EXPECT_EQ(read.vbd.hold_pinched, vbd.vbd.hold_pinched);
  EXPECT_EQ(read.vbd.coarse_correction, vbd.vbd.coarse_correction);
  EXPECT_EQ(read.vbd.hold_release_stretch, vbd.vbd.hold_release_stretch);
  EXPECT_EQ(read.vbd.untangle_rounds, vbd.vbd.untangle_rounds);
  EXPECT_EQ(read.vbd.untangle_step_m, vbd.vbd.untangle_step_m);
  EXPECT_EQ(gp::solverSettingYaml(read), gp::solverSettingYaml(vbd));
  auto refused = [&](const std::string& text, const std::string& needle) {
    std::ofstream(dir + "/solver.yaml") << text;
    gp::SolverConfig c = shipped.solver;
    try {
      gp::readSolverSetting(dir + "/solver.yaml", c);
      ADD_FAILURE() << text << " was accepted";
    } catch (const gp::FileError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("solver.yaml"), std::string::npos) << e.what();
    }
    EXPECT_EQ(c.substeps, shipped.solver.substeps) << "a refused file changes nothing";
  };
  // A dataset made before the solver had one Config per method wrote its holding and coarse level as flat keys.
  std::ofstream(dir + "/solver.yaml") << "method: vbd\nsubsteps: 4\nstretch_iterations: 20\nhold_pinched: true\n"
                                         "coarse_correction: false\nanderson_window: 2\n";
  const gp::SolverConfig old = gp::loadDatasetScene(dir, scene, GP_SOURCE_DIR).solver;
  EXPECT_TRUE(old.vbd.hold_pinched && old.newton.hold_pinched);
  EXPECT_FALSE(old.vbd.coarse_correction);
  EXPECT_EQ(old.vbd.anderson_window, 2);
  refused("method: vbd\nsubsteps: 0\n", "substeps");
  refused("method: multigrid\n", "multigrid");
  refused("method: vbd\nvbd: {hold_release_stretch: 0.8}\n", "hold_release_stretch");
  refused("method: vbd\nvbd: {untangle_rounds: -1}\n", "untangle_rounds");
  refused("method: vbd\nvbd: {untangle_step_m: 0}\n", "untangle_step_m");
  refused("method: vbd\nsweeps: 20\n", "sweeps");
  refused("substeps: [4]\n", "solver.yaml");
  std::filesystem::remove_all(dir);
}

TEST(GcnDataset, TheValidationErrorIsOnTheOriginalGarmentThroughTheDivision) {
  // Three multi-precision vertices, two original ones (the second halfway between the last two): the error is the
  // original garment's against its own physics, not the multi-precision mesh's against the carried physics.
  gp::GcnDataset data;
  data.multiprecision = true;
  data.original_from_mp.num_sources = 3;
  data.original_from_mp.addRow({{0, 1.0}});
  data.original_from_mp.addRow({{1, 0.5}, {2, 0.5}});
  gp::GcnSequence seq;
  seq.spec.name = "validation";
  MatrixX3fR X(3, 3), original(2, 3);
  X << 0, 0, 0, 1, 0, 0, 3, 0, 0;
  original << 0, 0, 0, 2, 0, 1;  // carried back, X is (0 0 0) and (2 0 0): 0 and 1 m away
  seq.physics = {X, X};          // on the multi-precision mesh it would read 0
  const std::vector<MatrixX3fR> rollout = {X};
  EXPECT_THROW(gp::originalGarmentErrorM(data, seq, rollout, 1), gp::InputError);  // no original physics kept
  seq.original_physics = {MatrixX3fR::Zero(2, 3), original};
  EXPECT_NEAR(gp::originalGarmentErrorM(data, seq, rollout, 1), 0.5, 1e-12);
  data.multiprecision = false;  // a single-precision model's mesh is the original
  EXPECT_NEAR(gp::originalGarmentErrorM(data, seq, rollout, 1), 0.0, 1e-12);
}

TEST(GcnDataset, ASequencesBodyFramesMadeWhenReadAreItsShapedBodysWhateverWasReadBefore) {
  // A loaded sequence keeps its poses and physics and makes each frame's body frame and residual when read. Fails if
  // the frames are made on the template body (no shape), with the garment bound at the shaped body instead of the
  // template (the truth grades the template's garment), if a frame depends on the one made before it (the skinner's
  // scratch), or if the history's lags are read off by one frame or unclamped before frame 0.
  const gp::TriangleMesh garment = gp_test::garment("trousers");
  gp::Betas broad = gp::Betas::Zero();
  broad[1] = 2.0;
  gp::GcnSequence seq;
  seq.poses = walkPoses(24, 1.0);
  seq.body = std::make_shared<const gp::BodyFrameMaker>(gp_test::mannequin(), garment, broad);
  gp::SmplBody body(gp_test::mannequin());
  body.setShape(broad);
  std::vector<gp::BodyFrame> expected(seq.poses.size());
  for (size_t t = 0; t < expected.size(); ++t) {
    gp::GarmentSkinner fresh(body, garment);
    gp::makeBodyFrame(fresh, seq.poses[t], expected[t]);
    seq.physics.push_back(expected[t].skinned_m.array() + 0.01f * static_cast<float>(t));
  }
  gp::BodyFrame frame;
  for (const int t : {7, 0, 7, 23}) {
    seq.bodyFrame(t, frame);
    EXPECT_EQ(frame.skinned_m, expected[t].skinned_m) << "frame " << t;
    EXPECT_EQ(frame.rotation, expected[t].rotation) << "frame " << t;
    EXPECT_EQ(frame.joints_m, expected[t].joints_m) << "frame " << t;
    EXPECT_EQ(frame.betas, expected[t].betas) << "frame " << t;
    MatrixX3fR r, r_expected;
    seq.residual(t, frame, r);
    gp::residualFromPositions(expected[t], seq.physics[t], r_expected);
    EXPECT_EQ(r, r_expected);
  }
  gp::SmplBody template_body(gp_test::mannequin());
  gp::GarmentSkinner on_template(template_body, garment);
  gp::BodyFrame unshaped;
  gp::makeBodyFrame(on_template, seq.poses[7], unshaped);
  EXPECT_GT((unshaped.skinned_m - expected[7].skinned_m).cwiseAbs().maxCoeff(), 1e-3f) << "the shape shows nothing";
  gp::GarmentSkinner bound_shaped(body, garment, gp::BindingBody::kCurrentShape);
  gp::makeBodyFrame(bound_shaped, seq.poses[7], unshaped);
  EXPECT_GT((unshaped.skinned_m - expected[7].skinned_m).cwiseAbs().maxCoeff(), 1e-3f) << "the binding shows nothing";
  const std::vector<int> lags = {1, 4, 16};
  std::vector<gp::BodyFrame> past;
  for (const int next : {22, 4}) {
    Eigen::VectorXf H(3 * gp::kGcnHistoryPerLag), H_expected(3 * gp::kGcnHistoryPerLag);
    seq.bodyFrame(next, frame);
    gp::historyFeatures(seq, next, frame, lags, past, H.data());
    gp::historyFeatures(expected, next, lags, H_expected.data());
    EXPECT_EQ(H, H_expected) << "frame " << next;
  }
}
