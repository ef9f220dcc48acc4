#include "garment_prediction/core/physics/cloth_scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/physics/solver_config_yaml.h"
#include "garment_prediction/core/physics/layered_grading.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/file_limits.h"
#include "garment_prediction/core/util/yaml_file.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/motion/motion_source.h"
#include "garment_prediction/core/motion/motion_variation.h"

namespace gp {

namespace {

std::string resolve(const std::string& path, const std::string& dir) {
  if (path.empty() || path[0] == '/' || path.rfind("procedural:", 0) == 0) return path;
  return dir + "/" + path;
}

Eigen::Vector3d readVector(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) throw FileError(file + ": '" + key + "' must be a list of 3 numbers");
  Eigen::Vector3d v(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
  if (!v.allFinite()) throw FileError(file + ": '" + key + "' is not finite");
  return v;
}

void readProcedural(const YAML::Node& n, const std::string& file, ProceduralConfig& p) {
  if (!n.IsMap()) throw FileError(file + ": 'procedural' must be a map");
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "fps") p.fps = v.as<double>();
    else if (key == "duration_s") p.duration_s = v.as<double>();
    else if (key == "cycle_s") p.cycle_s = v.as<double>();
    else if (key == "intensity") p.intensity = v.as<double>();
    else if (key == "seed") p.seed = v.as<unsigned>();
    else if (key == "random_max_hz") p.random_max_hz = v.as<double>();
    else throw FileError(file + ": unknown key 'procedural." + key + "'");
  }
  for (const double x : {p.fps, p.duration_s, p.cycle_s, p.random_max_hz}) {
    if (!std::isfinite(x) || x <= 0) throw FileError(file + ": 'procedural' fps, durations and rates must be positive");
  }
  if (!std::isfinite(p.intensity) || p.intensity < 0) throw FileError(file + ": 'procedural.intensity' must be >= 0");
}

// The scene files' names of the kinds, read by loadScene and written by sceneToYaml.
constexpr std::pair<SceneKind, const char*> kSceneKinds[] = {{SceneKind::kGarment, "garment"},
                                                            {SceneKind::kFlag, "flag"},
                                                            {SceneKind::kClothBall, "cloth_ball"},
                                                            {SceneKind::kBallThroughCloth, "ball_through_cloth"}};

const char* sceneKindName(SceneKind k) {
  for (const auto& [kind, name] : kSceneKinds) {
    if (kind == k) return name;
  }
  return "?";
}

void emitVector(YAML::Emitter& out, const char* key, const Eigen::Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

}  // namespace

std::string sceneToYaml(const SceneConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);  // every double reads back to the same bits
  out << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << sceneKindName(c.kind);
  out << YAML::Key << "material" << YAML::Value << c.material;
  out << YAML::Key << "materials" << YAML::Value << c.materials_path;
  out << YAML::Key << "fps" << YAML::Value << 1.0 / c.solver.frame_dt_s;
  out << YAML::Key << "solver" << YAML::Value << solverMethodName(c.solver.method);
  out << YAML::Key << "substeps" << YAML::Value << c.solver.substeps;
  out << YAML::Key << "stretch_iterations" << YAML::Value << c.solver.stretch_iterations;
  emitMethodConfigs(out, c.solver);
  emitVector(out, "gravity_m_s2", c.solver.gravity_m_s2);
  out << YAML::Key << "air_density_kg_m3" << YAML::Value << c.solver.air_density_kg_m3;
  if (c.kind == SceneKind::kGarment) {
    out << YAML::Key << "garment" << YAML::Value << c.garment_path;
    out << YAML::Key << "body_model" << YAML::Value << c.body_model_path;
    out << YAML::Key << "motion" << YAML::Value << c.motion;
    out << YAML::Key << "joint_map" << YAML::Value << c.joint_map_path;
    out << YAML::Key << "ramp_s" << YAML::Value << c.ramp_s;
    out << YAML::Key << "settle_s" << YAML::Value << c.settle_s;
    if (c.start_noise_m > 0) {
      out << YAML::Key << "start_noise_m" << YAML::Value << c.start_noise_m;
      out << YAML::Key << "start_noise_seed" << YAML::Value << c.start_noise_seed;
    }
    out << YAML::Key << "fit_to_body" << YAML::Value << c.fit_to_body;
    out << YAML::Key << "arm_clearance_m" << YAML::Value << c.arm_clearance_m;
    out << YAML::Key << "leg_clearance_m" << YAML::Value << c.leg_clearance_m;
    out << YAML::Key << "motion_start_s" << YAML::Value << c.motion_start_s;
    if (c.motion_speed != 1.0) out << YAML::Key << "motion_speed" << YAML::Value << c.motion_speed;
    if (c.motion_mirrored) out << YAML::Key << "motion_mirrored" << YAML::Value << true;
    out << YAML::Key << "pin_band_m" << YAML::Value << c.pin_band_m;
    if (c.betas) {
      out << YAML::Key << "betas" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int k = 0; k < kNumBetas; ++k) out << (*c.betas)[k];
      out << YAML::EndSeq;
    }
    const ProceduralConfig& p = c.procedural;
    out << YAML::Key << "procedural" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "fps" << YAML::Value << p.fps << YAML::Key << "duration_s" << YAML::Value << p.duration_s;
    out << YAML::Key << "cycle_s" << YAML::Value << p.cycle_s << YAML::Key << "intensity" << YAML::Value << p.intensity;
    out << YAML::Key << "seed" << YAML::Value << p.seed << YAML::Key << "random_max_hz" << YAML::Value
        << p.random_max_hz;
    out << YAML::EndMap;
  } else {
    out << YAML::Key << "grid" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.grid_x << c.grid_y << YAML::EndSeq;
    out << YAML::Key << "size_m" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.width_m << c.height_m
        << YAML::EndSeq;
    emitVector(out, "wind_mean_m_s", c.wind_mean_m_s);
    out << YAML::Key << "gust_amplitude_m_s" << YAML::Value << c.gust_amplitude_m_s;
    out << YAML::Key << "gust_period_s" << YAML::Value << c.gust_period_s;
    out << YAML::Key << "seed" << YAML::Value << c.seed;
    out << YAML::Key << "ball_radius_m" << YAML::Value << c.ball_radius_m;
    emitVector(out, "ball_center_m", c.ball_center_m);
    emitVector(out, "ball_velocity_m_s", c.ball_velocity_m_s);
    out << YAML::Key << "drop_height_m" << YAML::Value << c.drop_height_m;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

SceneConfig loadScene(const std::string& path, const std::string& package_dir) {
  const std::string text = readTextFile(path, kMaxYamlBytes, "scene file");
  const YAML::Node root = parseYaml(text, path);
  if (!root.IsMap()) throw FileError(path + ": a scene file is a YAML map");
  SceneConfig c;
  const size_t slash = path.find_last_of('/');
  c.name = path.substr(slash == std::string::npos ? 0 : slash + 1);
  c.name = c.name.substr(0, c.name.find_last_of('.'));
  c.materials_path = package_dir + "/config/materials.yaml";
  c.joint_map_path = package_dir + "/config/joint_maps/cmu.yaml";
  double fps = 30.0;
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      const YAML::Node& v = kv.second;
      if (key == "kind") {
        const std::string k = v.as<std::string>();
        const auto* found = std::find_if(std::begin(kSceneKinds), std::end(kSceneKinds),
                                         [&](const auto& kind) { return k == kind.second; });
        if (found == std::end(kSceneKinds)) {
          throw FileError(path + ": unknown kind '" + k + "' (garment, flag, cloth_ball, ball_through_cloth)");
        }
        c.kind = found->first;
      } else if (key == "material") c.material = v.as<std::string>();
      else if (key == "fps") fps = v.as<double>();
      else if (key == "substeps") c.solver.substeps = v.as<int>();
      else if (key == "stretch_iterations") c.solver.stretch_iterations = v.as<int>();
      else if (key == "solver") c.solver.method = parseSolverMethod(v.as<std::string>());
      else if (readMethodConfigKey(key, v, path, c.solver)) continue;  // the methods' settings, either form
      else if (key == "materials") c.materials_path = resolve(v.as<std::string>(), package_dir);
      else if (key == "gravity_m_s2") c.solver.gravity_m_s2 = readVector(v, path, key);
      else if (key == "air_density_kg_m3") c.solver.air_density_kg_m3 = v.as<double>();
      else if (key == "grid") {
        if (!v.IsSequence() || v.size() != 2) throw FileError(path + ": 'grid' must be [nx, ny]");
        c.grid_x = v[0].as<int>();
        c.grid_y = v[1].as<int>();
      } else if (key == "size_m") {
        if (!v.IsSequence() || v.size() != 2) throw FileError(path + ": 'size_m' must be [width, height]");
        c.width_m = v[0].as<double>();
        c.height_m = v[1].as<double>();
      } else if (key == "wind_mean_m_s") c.wind_mean_m_s = readVector(v, path, key);
      else if (key == "gust_amplitude_m_s") c.gust_amplitude_m_s = v.as<double>();
      else if (key == "gust_period_s") c.gust_period_s = v.as<double>();
      else if (key == "seed") c.seed = v.as<unsigned>();
      else if (key == "ball_radius_m") c.ball_radius_m = v.as<double>();
      else if (key == "ball_center_m") c.ball_center_m = readVector(v, path, key);
      else if (key == "ball_velocity_m_s") c.ball_velocity_m_s = readVector(v, path, key);
      else if (key == "drop_height_m") c.drop_height_m = v.as<double>();
      else if (key == "garment") c.garment_path = resolve(v.as<std::string>(), package_dir);
      else if (key == "body_model") c.body_model_path = resolve(v.as<std::string>(), package_dir);
      else if (key == "motion") c.motion = resolve(v.as<std::string>(), package_dir);
      else if (key == "joint_map") c.joint_map_path = resolve(v.as<std::string>(), package_dir);
      else if (key == "ramp_s") c.ramp_s = v.as<double>();
      else if (key == "settle_s") c.settle_s = v.as<double>();
      else if (key == "start_noise_m") c.start_noise_m = v.as<double>();
      else if (key == "start_noise_seed") c.start_noise_seed = v.as<unsigned>();
      else if (key == "fit_to_body") c.fit_to_body = v.as<bool>();
      else if (key == "arm_clearance_m") c.arm_clearance_m = v.as<double>();
      else if (key == "leg_clearance_m") c.leg_clearance_m = v.as<double>();
      else if (key == "motion_start_s") c.motion_start_s = v.as<double>();
      else if (key == "motion_speed") c.motion_speed = v.as<double>();
      else if (key == "motion_mirrored") c.motion_mirrored = v.as<bool>();
      else if (key == "pin_band_m") c.pin_band_m = v.as<double>();
      else if (key == "betas") {
        if (!v.IsSequence() || v.size() != kNumBetas) throw FileError(path + ": 'betas' must be a list of 10 numbers");
        Betas b;
        for (int k = 0; k < kNumBetas; ++k) b[k] = v[k].as<double>();
        if (!b.allFinite()) throw FileError(path + ": 'betas' is not finite");
        c.betas = b;
      } else if (key == "procedural") readProcedural(v, path, c.procedural);
      else throw FileError(path + ": unknown key '" + key + "'");
    }
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": " + e.what());
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) throw FileError(path + ": " + what);
  };
  require(std::isfinite(fps) && fps > 0, "fps must be positive");
  c.solver.frame_dt_s = 1.0 / fps;
  require(c.grid_x >= 2 && c.grid_y >= 2, "grid must be at least [2, 2]");
  require(std::isfinite(c.width_m) && c.width_m > 0 && std::isfinite(c.height_m) && c.height_m > 0,
          "size_m must be positive");
  require(std::isfinite(c.gust_amplitude_m_s) && c.gust_amplitude_m_s >= 0, "gust_amplitude_m_s must be >= 0");
  require(std::isfinite(c.gust_period_s) && c.gust_period_s > 0, "gust_period_s must be positive");
  require(std::isfinite(c.ball_radius_m) && c.ball_radius_m > 0, "ball_radius_m must be positive");
  require(std::isfinite(c.ramp_s) && c.ramp_s >= 0, "ramp_s must be non-negative");
  require(std::isfinite(c.settle_s) && c.settle_s >= 0, "settle_s must be non-negative");
  require(std::isfinite(c.start_noise_m) && c.start_noise_m >= 0, "start_noise_m must be non-negative");
  require(std::isfinite(c.arm_clearance_m) && c.arm_clearance_m >= 0, "arm_clearance_m must be non-negative");
  require(std::isfinite(c.leg_clearance_m) && c.leg_clearance_m >= 0, "leg_clearance_m must be non-negative");
  require(std::isfinite(c.motion_start_s) && c.motion_start_s >= 0, "motion_start_s must be non-negative");
  require(std::isfinite(c.motion_speed) && c.motion_speed >= kMinMotionSpeed && c.motion_speed <= kMaxMotionSpeed,
          "motion_speed must be in [" + std::to_string(kMinMotionSpeed) + ", " + std::to_string(kMaxMotionSpeed) + "]");
  require(std::isfinite(c.pin_band_m) && c.pin_band_m >= 0, "pin_band_m must be non-negative");
  require(std::isfinite(c.solver.air_density_kg_m3) && c.solver.air_density_kg_m3 >= 0,
          "air_density_kg_m3 must be non-negative");
  try {
    validateSolverConfig(c.solver);  // substeps, iterations, the projective method's settings
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  if (c.kind == SceneKind::kGarment) {
    require(!c.garment_path.empty() && !c.body_model_path.empty() && !c.motion.empty(),
            "a garment scene needs 'garment', 'body_model' and 'motion'");
  }
  return c;
}

TriangleMesh makeGrid(int nx, int ny, double width_m, double height_m, const Eigen::Vector3d& origin,
                      const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  if (nx < 2 || ny < 2) throw InputError("grid needs at least 2 x 2 vertices");
  TriangleMesh m;
  m.V.resize(nx * ny, 3);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      m.V.row(j * nx + i) = (origin + (width_m * i / (nx - 1)) * u + (height_m * j / (ny - 1)) * v).transpose();
    }
  }
  m.F.resize(2 * (nx - 1) * (ny - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < ny; ++j) {
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.F.row(f++) << a, b, d;
        m.F.row(f++) << a, d, c;
      } else {
        m.F.row(f++) << a, b, c;
        m.F.row(f++) << b, d, c;
      }
    }
  }
  return m;
}

ClothScene::ClothScene(const SceneConfig& config) : config_(config) {
  const ClothMaterial material = loadMaterial(config_.materials_path, config_.material);
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  switch (config_.kind) {
    case SceneKind::kFlag: {
      // Hanging from a pole along y at x = 0, in the x-y plane; the top edge at 2 m.
      rest_ = makeGrid(config_.grid_x, config_.grid_y, config_.width_m, config_.height_m,
                       Eigen::Vector3d(0, 2.0 - config_.height_m, 0), ex, ey);
      solver_ = std::make_unique<ClothSolver>(rest_, material, config_.solver);
      std::vector<int> pole;
      for (int j = 0; j < config_.grid_y; ++j) pole.push_back(j * config_.grid_x);
      solver_->setPinned(pole);
      std::mt19937 rng(config_.seed);
      std::uniform_real_distribution<double> scale(0.6, 1.6), phase(0.0, 2.0 * M_PI);
      for (int k = 0; k < 3; ++k) {
        gust_hz_.push_back(scale(rng) / config_.gust_period_s);
        gust_phase_.push_back(phase(rng));
      }
      solver_->setWind(windAt(0.0));
      break;
    }
    case SceneKind::kClothBall: {
      // A horizontal sheet centred above the ball, falling onto it and the floor.
      const Eigen::Vector3d origin(-0.5 * config_.width_m, config_.drop_height_m, -0.5 * config_.height_m);
      rest_ = makeGrid(config_.grid_x, config_.grid_y, config_.width_m, config_.height_m, origin, ex, ez);
      solver_ = std::make_unique<ClothSolver>(rest_, material, config_.solver);
      solver_->setSpheres({{config_.ball_center_m, config_.ball_velocity_m_s, config_.ball_radius_m}});
      solver_->setPlanes({{ey, 0.0}});
      break;
    }
    case SceneKind::kBallThroughCloth: {
      // A curtain in the x-y plane pinned along its top edge; the ball moves through it along its velocity.
      const Eigen::Vector3d origin(-0.5 * config_.width_m, 2.0 - config_.height_m, 0.0);
      rest_ = makeGrid(config_.grid_x, config_.grid_y, config_.width_m, config_.height_m, origin, ex, ey);
      solver_ = std::make_unique<ClothSolver>(rest_, material, config_.solver);
      std::vector<int> top;
      for (int i = 0; i < config_.grid_x; ++i) top.push_back((config_.grid_y - 1) * config_.grid_x + i);
      solver_->setPinned(top);
      solver_->setSpheres({{config_.ball_center_m, config_.ball_velocity_m_s, config_.ball_radius_m}});
      break;
    }
    case SceneKind::kGarment: {
      auto model = std::make_shared<const BodyModel>(loadBodyModel(config_.body_model_path));
      body_ = std::make_unique<SmplBody>(model);
      MotionSourceConfig source;
      source.joint_map_path = config_.joint_map_path;
      source.procedural = config_.procedural;
      motion_ = openMotion(config_.motion, *body_, source);
      if (motion_.frames.empty()) throw InputError(config_.motion + ": the motion has no frames");
      if (config_.motion_start_s > 0) {
        const long first = std::lround(config_.motion_start_s * motion_.fps);
        if (first >= static_cast<long>(motion_.frames.size())) {
          throw InputError(config_.motion + ": motion_start_s " + std::to_string(config_.motion_start_s) +
                           " s is past the motion's end (" + std::to_string(motion_.durationS()) + " s)");
        }
        motion_.frames.erase(motion_.frames.begin(), motion_.frames.begin() + first);
      }
      motion_ = retimed(motion_, config_.motion_speed);
      if (config_.motion_mirrored) motion_ = mirrored(motion_);
      if (config_.betas) {
        for (SmplPose& p : motion_.frames) p.betas = *config_.betas;
      }
      MatrixX3dR template_placed;
      if (config_.fit_to_body) {
        body_->setShape(Betas::Zero());
        skinner_ = std::make_unique<GarmentSkinner>(*body_, loadMesh(config_.garment_path));
        placeGarmentAtRest(motion_.frames.front());
        template_placed = skinned_.cast<double>();
        body_->setShape(motion_.frames.front().betas);
        skinner_->refreshShape();
      } else {
        body_->setShape(motion_.frames.front().betas);
        skinner_ = std::make_unique<GarmentSkinner>(*body_, loadMesh(config_.garment_path), BindingBody::kCurrentShape);
      }
      collider_ = makeBodyCollider(*body_);
      for (SmplPose& p : motion_.frames) p = openedLimbs(p);
      // Start in the rest pose at the motion's first root placement: the skinned rest garment.
      placeGarmentAtRest(motion_.frames.front());
      rest_ = TriangleMesh{skinned_.cast<double>(), skinner_->restMesh().F};
      if (config_.fit_to_body) {
        LayeredGradingConfig grading;
        grading.thickness_m = config_.solver.vbd.self_thickness_m;
        rest_.V = gradeWithoutCrossing(template_placed, rest_.V, rest_.F, grading);
      }
      solver_ = std::make_unique<ClothSolver>(rest_, material, config_.solver);
      if (config_.pin_band_m > 0) {
        const double top = skinner_->restMesh().V.col(1).maxCoeff();
        std::vector<int> band;
        for (int i = 0; i < skinner_->numVertices(); ++i) {
          if (skinner_->restMesh().V(i, 1) > top - config_.pin_band_m) band.push_back(i);
        }
        solver_->setPinned(band);
        pin_targets_.resize(band.size(), 3);
      }
      solver_->setBody(collider_, [this](double u) {
        return body_->skeleton(interpolatePoses(pose_, next_pose_, u)).skinning;
      });
      if (config_.start_noise_m > 0) {
        std::mt19937 rng(config_.start_noise_seed);
        const double per_axis = config_.start_noise_m / std::sqrt(3.0);  // so no vertex moves further
        std::uniform_real_distribution<double> u(-per_axis, per_axis);
        MatrixX3dR X = rest_.V;
        for (int i = 0; i < X.rows(); ++i) X.row(i) += Eigen::RowVector3d(u(rng), u(rng), u(rng));
        solver_->reset(X);
      }
      break;
    }
  }
}

ClothScene::~ClothScene() = default;

SmplPose ClothScene::ramped(const SmplPose& target, double t_s) const {
  if (t_s >= config_.ramp_s) return target;
  // The rest pose placed and turned like the target's root, so the body does not spin inside its garment.
  SmplPose rest;
  rest.betas = target.betas;
  rest.trans_m = target.trans_m;
  rest.pose_rad.head<3>() = target.pose_rad.head<3>();
  const double x = std::max(0.0, t_s) / config_.ramp_s;
  return interpolatePoses(rest, target, x * x * (3.0 - 2.0 * x));
}

SmplPose ClothScene::openedLimbs(const SmplPose& pose) const {
  return openLimbs(*body_, pose, {config_.arm_clearance_m, config_.leg_clearance_m});
}

int preRollFrames(const SceneConfig& config) {
  if (config.kind != SceneKind::kGarment) return 0;
  return static_cast<int>(std::lround((config.ramp_s + config.settle_s) / config.solver.frame_dt_s));
}

int ClothScene::firstMotionFrame() const { return preRollFrames(config_); }

SmplPose ClothScene::motionPose(int frame) const {
  // The ramp blends from the rest pose into the first frame, the hold keeps it, then the motion plays at the
  // scene's frame rate, forward and backward (a loop would jump from the last pose to the first).
  const double t = frame * config_.solver.frame_dt_s, preroll_s = config_.ramp_s + config_.settle_s;
  if (t < preroll_s) return ramped(motion_.frames.front(), t);
  return motion_.samplePingPong(t - preroll_s);
}

void ClothScene::placeGarmentAtRest(const SmplPose& pose) {
  pose_ = ramped(pose, 0.0);
  skinner_->skin(pose_, body_->skeleton(pose_), skinned_);
}

Eigen::Vector3d ClothScene::windAt(double t_s) const {
  double gust = 0.0;
  for (size_t k = 0; k < gust_hz_.size(); ++k) gust += std::sin(2.0 * M_PI * gust_hz_[k] * t_s + gust_phase_[k]);
  const Eigen::Vector3d dir = config_.wind_mean_m_s.norm() > 0 ? config_.wind_mean_m_s.normalized() : Eigen::Vector3d::UnitX();
  return config_.wind_mean_m_s + (config_.gust_amplitude_m_s * gust / 3.0) * dir;
}

void ClothScene::drivePose(const SmplPose& pose, bool restart) {
  if (config_.kind != SceneKind::kGarment) return;
  if (!driven_ || restart) {
    if (pose.betas != body_->betas()) {
      body_->setShape(pose.betas);
      skinner_->refreshShape();
      collider_ = makeBodyCollider(*body_);
      solver_->setBody(collider_, [this](double u) {
        return body_->skeleton(interpolatePoses(pose_, next_pose_, u)).skinning;
      });
    }
    placeGarmentAtRest(openedLimbs(pose));
    solver_->reset(skinned_.cast<double>());
    drive_start_frame_ = frame_;
  }
  driven_ = openedLimbs(pose);
}

void ClothScene::step() {
  if (config_.kind == SceneKind::kFlag) solver_->setWind(windAt(timeS()));
  if (config_.kind == SceneKind::kGarment) {
    next_pose_ = driven_ ? ramped(*driven_, (frame_ + 1 - drive_start_frame_) * config_.solver.frame_dt_s)
                         : motionPose(frame_ + 1);
  }
  if (config_.kind == SceneKind::kGarment && !solver_->pinned().empty()) {
    skinner_->skin(next_pose_, body_->skeleton(next_pose_), skinned_);
    const auto& pins = solver_->pinned();
    for (size_t k = 0; k < pins.size(); ++k) pin_targets_.row(k) = skinned_.row(pins[k]).cast<double>();
    solver_->setPinTargets(pin_targets_);
  }
  solver_->step();
  if (config_.kind == SceneKind::kGarment) pose_ = next_pose_;
  ++frame_;
}

}  // namespace gp
