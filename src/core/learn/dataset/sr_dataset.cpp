#include "garment_prediction/core/learn/dataset/sr_dataset.h"

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/yaml_file.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/learn/sr/geometry_image.h"

namespace gp {

std::vector<SrSequenceSpec> defaultSrPlan(const SrDatasetConfig& c) {
  if (c.sequences < 2 || c.validation < 1 || c.validation >= c.sequences) {
    throw InputError("sr plan: need at least one training and one validation sequence");
  }
  std::vector<SrSequenceSpec> plan;
  for (int i = 0; i < c.sequences; ++i) {
    SrSequenceSpec s;
    s.seed = c.first_seed + i;
    s.validation = i >= c.sequences - c.validation;
    s.name = (s.validation ? "val_" : "train_") + std::to_string(s.seed);
    plan.push_back(s);
  }
  return plan;
}

std::string srPlanYaml(const SrDatasetConfig& c, const std::vector<SrSequenceSpec>& plan) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "coarse_grid" << YAML::Value << c.coarse_grid << YAML::Key << "fine_grid" << YAML::Value
      << c.fine_grid << YAML::Key << "coarse_substeps" << YAML::Value << c.coarse_substeps << YAML::Key
      << "fine_substeps" << YAML::Value << c.fine_substeps << YAML::Key << "frames" << YAML::Value << c.frames;
  out << YAML::Key << "sequences" << YAML::Value << YAML::BeginSeq;
  for (const SrSequenceSpec& s : plan) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name << YAML::Key << "seed" << YAML::Value << s.seed
        << YAML::Key << "split" << YAML::Value << (s.validation ? "validation" : "training") << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void loadSrPlan(const std::string& path, SrDatasetConfig& c, std::vector<SrSequenceSpec>& plan) {
  std::ifstream probe(path);
  if (!probe) throw FileError(path + ": missing (make the dataset with gp dataset --scene)");
  const YAML::Node root = loadYamlFile(path, "SR dataset plan");
  try {
    c.coarse_grid = root["coarse_grid"].as<int>();
    c.fine_grid = root["fine_grid"].as<int>();
    c.coarse_substeps = root["coarse_substeps"].as<int>();
    c.fine_substeps = root["fine_substeps"].as<int>();
    c.frames = root["frames"].as<int>();
    plan.clear();
    std::set<std::string> names;
    for (const YAML::Node& n : root["sequences"]) {
      SrSequenceSpec s;
      s.name = n["name"].as<std::string>();
      s.seed = n["seed"].as<unsigned>();
      const std::string split = n["split"].as<std::string>();
      if (split != "training" && split != "validation") throw FileError(path + ": split must be training or validation");
      s.validation = split == "validation";
      if (!names.insert(s.name).second) throw FileError(path + ": sequence name '" + s.name + "' repeats");
      plan.push_back(s);
    }
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": " + e.what());
  }
  if (plan.empty() || c.coarse_grid < 2 || c.fine_grid <= c.coarse_grid || c.frames < 1) {
    throw FileError(path + ": empty plan or invalid grid sizes");
  }
}

SceneConfig srSceneForSequence(const SceneConfig& base, const SrSequenceSpec& spec, int grid, int substeps) {
  if (base.kind == SceneKind::kGarment) throw InputError(base.name + ": super-resolution datasets need a grid scene");
  SceneConfig c = base;
  c.grid_x = c.grid_y = grid;
  c.solver.substeps = substeps;
  std::mt19937 rng(spec.seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  switch (base.kind) {
    case SceneKind::kFlag: {
      c.seed = spec.seed;
      const double speed = uniform(4.0, 8.0), yaw = uniform(-25.0, 25.0) * M_PI / 180.0, lift = uniform(0.0, 1.5);
      c.wind_mean_m_s = Eigen::Vector3d(speed * std::cos(yaw), lift, speed * std::sin(yaw));
      c.gust_amplitude_m_s = uniform(2.0, 4.0);
      break;
    }
    case SceneKind::kClothBall: {
      c.ball_radius_m = uniform(0.22, 0.35);
      c.ball_center_m = Eigen::Vector3d(uniform(-0.15, 0.15), c.ball_radius_m, uniform(-0.15, 0.15));
      c.drop_height_m = uniform(0.7, 1.0);
      break;
    }
    case SceneKind::kBallThroughCloth: {
      c.ball_center_m.y() = uniform(1.2, 1.6);
      c.ball_velocity_m_s.z() = uniform(0.8, 1.6) * (c.ball_velocity_m_s.z() < 0 ? -1.0 : 1.0);
      break;
    }
    case SceneKind::kGarment:
      break;
  }
  return c;
}

MatrixX3dR SrTracking::targets(const MatrixX3dR& coarse) const {
  MatrixX3dR T = MatrixX3dR::Zero(target_rows.size(), 3);
  for (size_t k = 0; k < target_rows.size(); ++k) {
    for (const auto& [v, w] : target_rows[k]) T.row(k) += w * coarse.row(v);
  }
  return T;
}

SrTracking makeSrTracking(int coarse_grid, int fine_grid) {
  if (coarse_grid < 2 || fine_grid <= coarse_grid) throw InputError("tracking: the fine grid must be finer than the coarse");
  const int nc = coarse_grid, nf = fine_grid;
  // Where each fine vertex lies on the coarse surface: the coarse grid's triangles sampled at the fine grid's uv
  // (the fine grid is its own n x n image).
  const MatrixX2dR uv_c = gridUv(nc, nc);
  TriangleMesh coarse_sheet = makeGrid(nc, nc, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                       Eigen::Vector3d::UnitY());
  const GeometryImageSampler on_coarse = makeImageSampler(uv_c, coarse_sheet.F, nf);
  SrTracking t;
  const double h = 1.0 / (nc - 1);
  for (int cj = 0; cj < nc; ++cj) {
    for (int ci = 0; ci < nc; ++ci) {
      ClothSolver::TrackingWindow w;
      std::map<int, double> row;
      const double u0 = ci * h, v0 = cj * h;
      const int lo_i = std::max(0, static_cast<int>(std::floor((u0 - h) * (nf - 1)))),
                hi_i = std::min(nf - 1, static_cast<int>(std::ceil((u0 + h) * (nf - 1))));
      const int lo_j = std::max(0, static_cast<int>(std::floor((v0 - h) * (nf - 1)))),
                hi_j = std::min(nf - 1, static_cast<int>(std::ceil((v0 + h) * (nf - 1))));
      double sum = 0.0;
      for (int fj = lo_j; fj <= hi_j; ++fj) {
        for (int fi = lo_i; fi <= hi_i; ++fi) {
          const double du = std::abs(static_cast<double>(fi) / (nf - 1) - u0) / h;
          const double dv = std::abs(static_cast<double>(fj) / (nf - 1) - v0) / h;
          const double weight = std::max(0.0, 1.0 - du) * std::max(0.0, 1.0 - dv);
          if (weight <= 0) continue;
          const int fv = fj * nf + fi;
          w.vertices.push_back(fv);
          w.weights.push_back(weight);
          sum += weight;
          for (int k = 0; k < 3; ++k) row[on_coarse.corners(fv, k)] += weight * on_coarse.weights(fv, k);
        }
      }
      std::vector<std::pair<int, double>> r;
      for (const auto& [v, x] : row) {
        if (x > 0) r.emplace_back(v, x / sum);
      }
      t.windows.push_back(std::move(w));
      t.target_rows.push_back(std::move(r));
    }
  }
  return t;
}

namespace {

void checkFinite(const ClothScene& scene, const std::string& what, int frame) {
  if (!scene.solver().positions().allFinite()) {
    throw InputError(what + ": simulation blew up at frame " + std::to_string(frame) + " (non-finite positions)");
  }
}

}  // namespace

SrPair simulateSrPair(const SceneConfig& base, const SrSequenceSpec& spec, const SrDatasetConfig& config,
                      bool free_fine, const std::function<void(int, int)>& on_frame) {
  const int T = config.frames, total = T * (free_fine ? 3 : 2);
  int done = 0;
  auto tick = [&] {
    if (on_frame) on_frame(++done, total);
  };
  SrPair pair;
  const SceneConfig coarse_cfg = srSceneForSequence(base, spec, config.coarse_grid, config.coarse_substeps);
  const SceneConfig fine_cfg = srSceneForSequence(base, spec, config.fine_grid, config.fine_substeps);
  {
    ClothScene scene(coarse_cfg);
    pair.coarse = emptySequence(coarse_cfg, scene);
    for (int f = 0; f < T; ++f) {
      scene.step();
      checkFinite(scene, spec.name + " coarse", f);
      pair.coarse.frames.push_back(scene.solver().positions().cast<float>());
      tick();
    }
  }
  {
    ClothScene scene(fine_cfg);
    pair.fine = emptySequence(fine_cfg, scene);
    const SrTracking tracking = makeSrTracking(config.coarse_grid, config.fine_grid);
    scene.solver().setTracking(tracking.windows);
    for (int f = 0; f < T; ++f) {
      scene.solver().setTrackingTargets(tracking.targets(pair.coarse.frames[f].cast<double>()));
      scene.step();
      checkFinite(scene, spec.name + " fine", f);
      pair.fine.frames.push_back(scene.solver().positions().cast<float>());
      tick();
    }
  }
  if (free_fine) {
    ClothScene scene(fine_cfg);
    pair.fine_free = emptySequence(fine_cfg, scene);
    for (int f = 0; f < T; ++f) {
      scene.step();
      checkFinite(scene, spec.name + " free fine", f);
      pair.fine_free.frames.push_back(scene.solver().positions().cast<float>());
      tick();
    }
  }
  return pair;
}

}  // namespace gp
