#include "garment_prediction/core/learn/dataset/garment_dataset.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/motion/motion_variation.h"
#include "garment_prediction/core/motion/procedural_motion.h"
#include "garment_prediction/core/physics/solver_config_yaml.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/fnv_hash.h"
#include "garment_prediction/core/util/file_limits.h"
#include "garment_prediction/core/util/yaml_file.h"

namespace gp {

Betas datasetBodyShape(int index) {
  if (index < 0 || index > 1) throw InputError("body shape index " + std::to_string(index) + " (expected 0 or 1)");
  Betas b = Betas::Zero();
  // 0: taller, broader shoulders, wider torso; 1: shorter, slimmer, wider hips.
  const double s = index == 0 ? 1.0 : -1.0;
  b[0] = 0.8 * s;
  b[1] = 0.5 * s;
  b[2] = 0.6 * s;
  b[5] = 1.0 * s;
  b[6] = -0.8 * s;
  return b;
}

std::vector<DatasetSequenceSpec> defaultDatasetPlan(const GarmentDatasetConfig& config) {
  struct Motion {
    std::string name, spec;
    ProceduralConfig procedural;
    bool validation;
    double start_s = 0.0;
    std::string joint_map;
    double speed = 1.0;
    bool mirrored = false;
  };
  auto procedural = [](ProceduralKind kind, double cycle_s, double intensity, unsigned seed) {
    ProceduralConfig p;
    p.kind = kind;
    p.cycle_s = cycle_s;
    p.intensity = intensity;
    p.seed = seed;
    p.duration_s = 20.0;
    return p;
  };
  const std::string cmu = config.cmu_dir + "/01_01.bvh";
  const std::string boxing = config.cmu_dir + "/Boxing_Toes.bvh";
  const std::string boxing_map = "motion_analysis.yaml";
  const std::vector<Motion> motions = {
      {"walk", "procedural:walk", procedural(ProceduralKind::kWalk, 1.1, 1.0, 0), false},
      {"walk_fast", "procedural:walk", procedural(ProceduralKind::kWalk, 0.8, 1.3, 0), false},
      {"arm_raise", "procedural:arm_raise", procedural(ProceduralKind::kArmRaise, 1.6, 1.0, 0), false},
      {"arm_raise_small", "procedural:arm_raise", procedural(ProceduralKind::kArmRaise, 1.1, 0.6, 0), false},
      {"random1", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 1), false},
      {"random2", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 2), false},
      {"random3", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 0.8, 3), false},
      // Six more random motions: the GCN overfits the first three (README, The subgraph GCN).
      {"random4", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 4), false},
      {"random5", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 0.8, 5), false},
      {"random6", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 6), false},
      {"random7", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 0.8, 7), false},
      {"random8", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 8), false},
      {"random9", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 0.8, 9), false},
      // The capture's windows (it is 22.9 s long; a sequence plays motion_frames at 30 Hz from its start), mirrored
      // left for right, and played faster and slower: the one capture source trained on, made to cover more.
      {"cmu01_01", cmu, ProceduralConfig(), false},
      {"cmu01_01_b", cmu, ProceduralConfig(), false, 7.0},
      {"cmu01_01_c", cmu, ProceduralConfig(), false, 14.0},
      {"cmu01_01_mirrored", cmu, ProceduralConfig(), false, 0.0, "", 1.0, true},
      {"cmu01_01_mirrored_c", cmu, ProceduralConfig(), false, 14.0, "", 1.0, true},
      {"cmu01_01_fast", cmu, ProceduralConfig(), false, 0.0, "", 1.5},
      {"cmu01_01_slow", cmu, ProceduralConfig(), false, 7.0, "", 0.7},
      {"cmu01_03", config.cmu_dir + "/01_03.bvh", ProceduralConfig(), true},
      {"random101", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 1.0, 101), true},
      {"random102", "procedural:random", procedural(ProceduralKind::kRandom, 1.1, 0.8, 102), true},
      // A whole capture source held out of training: another performer, another skeleton and other poses (guard,
      // punches, footwork), 30.7 s, two windows.
      {"boxing", boxing, ProceduralConfig(), true, 0.0, boxing_map},
      {"boxing_c", boxing, ProceduralConfig(), true, 14.0, boxing_map},
  };
  std::vector<DatasetSequenceSpec> plan;
  auto add = [&](const Motion& m, const std::string& name, const Betas& betas) {
    DatasetSequenceSpec s;
    s.name = name;
    s.motion = m.spec;
    s.procedural = m.procedural;
    s.betas = betas;
    s.validation = m.validation;
    s.motion_start_s = m.start_s;
    s.joint_map = m.joint_map;
    s.motion_speed = m.speed;
    s.mirrored = m.mirrored;
    plan.push_back(s);
  };
  for (int shape = 0; shape < 2; ++shape) {
    for (const Motion& m : motions) add(m, m.name + "_shape" + std::to_string(shape), datasetBodyShape(shape));
  }
  // Bodies between and around the two: each sequence its own shape, drawn by its index (a plan is the same every
  // time it is made).
  const std::set<std::string> varied = {"walk",       "arm_raise",         "random1",       "random4",
                                        "random7",    "cmu01_01",          "cmu01_01_b",    "cmu01_01_c",
                                        "cmu01_01_mirrored", "cmu01_01_fast", "cmu01_03",   "random101",
                                        "boxing"};
  int drawn = 0;
  for (int k = 0; k < config.varied_shapes; ++k) {
    for (const Motion& m : motions) {
      if (!varied.count(m.name)) continue;
      add(m, m.name + "_varied" + std::to_string(k), variedBodyShape(drawn++, config.varied_shape_range));
    }
  }
  return plan;
}

Betas variedBodyShape(int index, double range) {
  if (index < 0 || !(range >= 0.0)) throw InputError("varied body shape " + std::to_string(index) + " of range " + std::to_string(range));
  std::mt19937 rng(1000u + static_cast<unsigned>(index));
  std::uniform_real_distribution<double> u(-range, range);
  Betas b = Betas::Zero();
  for (int k : {0, 1, 2, 5, 6}) b[k] = u(rng);
  return b;
}

DatasetSequenceSpec evaluationSequenceSpec(const std::string& motion, const std::string& joint_map, double start_s,
                                           int motion_frames, const std::vector<double>& betas, unsigned seed) {
  DatasetSequenceSpec spec;
  spec.motion = motion;
  spec.joint_map = joint_map;
  spec.motion_start_s = start_s;
  spec.validation = true;
  if (!std::isfinite(start_s) || start_s < 0.0) throw InputError("motion start " + std::to_string(start_s) + " s");
  if (motion_frames < 1) throw InputError("motion frames " + std::to_string(motion_frames) + " (at least 1)");
  const std::string procedural = "procedural:";
  const bool is_procedural = motion.rfind(procedural, 0) == 0;
  if (is_procedural) {
    spec.procedural.kind = parseProceduralKind(motion.substr(procedural.size()));
    spec.procedural.seed = seed;
    spec.procedural.duration_s = start_s + motion_frames / 30.0 + 2.0;
  } else if (!std::filesystem::exists(motion)) {
    throw InputError("no such motion file: " + motion);
  }
  if (betas.size() > static_cast<size_t>(kNumBetas)) {
    throw InputError(std::to_string(betas.size()) + " betas, the body has " + std::to_string(kNumBetas));
  }
  spec.betas = datasetBodyShape(0);
  if (!betas.empty()) {
    spec.betas.setZero();
    for (size_t k = 0; k < betas.size(); ++k) {
      if (!std::isfinite(betas[k]) || std::abs(betas[k]) > 5.0) {
        throw InputError("beta " + std::to_string(k) + " is " + std::to_string(betas[k]) + " (finite, within +-5)");
      }
      spec.betas[static_cast<int>(k)] = betas[k];
    }
  }
  std::ostringstream key;
  key.precision(17);
  key << motion << '|' << joint_map << '|' << start_s << '|' << motion_frames << '|' << (is_procedural ? seed : 0u);
  for (int k = 0; k < kNumBetas; ++k) key << '|' << spec.betas[k];
  Fnv1a h;
  h.text(key.str());
  char suffix[9];
  std::snprintf(suffix, sizeof suffix, "%08llx", static_cast<unsigned long long>(h.value() >> 32));
  const std::string stem = is_procedural ? motion.substr(procedural.size()) + "_seed" + std::to_string(seed)
                                         : std::filesystem::path(motion).stem().string();
  spec.name = "eval_" + stem + "_" + suffix;
  return spec;
}

std::string planYaml(const std::vector<DatasetSequenceSpec>& plan) {
  YAML::Emitter out;
  out << YAML::BeginSeq;
  for (const DatasetSequenceSpec& s : plan) {
    out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << s.name << YAML::Key << "motion" << YAML::Value
        << s.motion << YAML::Key << "split" << YAML::Value << (s.validation ? "validation" : "training");
    out << YAML::Key << "betas" << YAML::Value << YAML::Flow << std::vector<double>(s.betas.data(), s.betas.data() + kNumBetas);
    if (s.motion_start_s != 0.0) out << YAML::Key << "motion_start_s" << YAML::Value << s.motion_start_s;
    if (!s.joint_map.empty()) out << YAML::Key << "joint_map" << YAML::Value << s.joint_map;
    if (s.motion_speed != 1.0) out << YAML::Key << "motion_speed" << YAML::Value << s.motion_speed;
    if (s.mirrored) out << YAML::Key << "mirrored" << YAML::Value << true;
    if (s.motion.rfind("procedural:", 0) == 0) {
      out << YAML::Key << "cycle_s" << YAML::Value << s.procedural.cycle_s << YAML::Key << "intensity" << YAML::Value
          << s.procedural.intensity << YAML::Key << "seed" << YAML::Value << s.procedural.seed << YAML::Key
          << "duration_s" << YAML::Value << s.procedural.duration_s;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  return std::string(out.c_str()) + "\n";
}

std::vector<DatasetSequenceSpec> parsePlan(const std::string& yaml_text, const std::string& what) {
  std::vector<DatasetSequenceSpec> plan;
  std::set<std::string> names;
  try {
    const YAML::Node root = parseYaml(yaml_text, what);
    if (!root.IsSequence()) throw FileError(what + ": expected a list of sequences");
    for (size_t i = 0; i < root.size(); ++i) {
      const YAML::Node n = root[i];
      DatasetSequenceSpec s;
      s.name = n["name"].as<std::string>();
      s.motion = n["motion"].as<std::string>();
      const std::string split = n["split"].as<std::string>();
      if (split != "training" && split != "validation") {
        throw FileError(what + ": entry " + std::to_string(i) + ": split '" + split + "' (training | validation)");
      }
      s.validation = split == "validation";
      const auto betas = n["betas"].as<std::vector<double>>();
      if (betas.size() != kNumBetas) throw FileError(what + ": entry " + s.name + ": betas need 10 values");
      for (int k = 0; k < kNumBetas; ++k) s.betas[k] = betas[k];
      if (n["cycle_s"]) s.procedural.cycle_s = n["cycle_s"].as<double>();
      if (n["intensity"]) s.procedural.intensity = n["intensity"].as<double>();
      if (n["seed"]) s.procedural.seed = n["seed"].as<unsigned>();
      if (n["duration_s"]) s.procedural.duration_s = n["duration_s"].as<double>();
      if (n["motion_start_s"]) s.motion_start_s = n["motion_start_s"].as<double>();
      if (n["joint_map"]) s.joint_map = n["joint_map"].as<std::string>();
      if (n["motion_speed"]) s.motion_speed = n["motion_speed"].as<double>();
      if (n["mirrored"]) s.mirrored = n["mirrored"].as<bool>();
      if (!std::isfinite(s.motion_speed) || s.motion_speed < kMinMotionSpeed || s.motion_speed > kMaxMotionSpeed) {
        throw FileError(what + ": entry " + s.name + ": motion_speed " + std::to_string(s.motion_speed) + " (expected " +
                        std::to_string(kMinMotionSpeed) + " to " + std::to_string(kMaxMotionSpeed) + ")");
      }
      if (!std::isfinite(s.motion_start_s) || s.motion_start_s < 0) {
        throw FileError(what + ": entry " + s.name + ": motion_start_s must be non-negative");
      }
      if (!names.insert(s.name).second) throw FileError(what + ": sequence name '" + s.name + "' appears twice");
      plan.push_back(s);
    }
  } catch (const YAML::Exception& e) {
    throw FileError(what + ": " + e.what());
  }
  return plan;
}

std::vector<DatasetSequenceSpec> loadPlan(const std::string& path) {
  std::ifstream probe(path);
  if (!probe) throw FileError(path + ": missing (make the dataset with gp dataset)");
  return parsePlan(readTextFile(path, kMaxYamlBytes, "dataset plan"), path);
}

std::string solverSettingYaml(const SolverConfig& solver) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);  // every double reads back to the same bits
  out << YAML::BeginMap << YAML::Key << "method" << YAML::Value << solverMethodName(solver.method) << YAML::Key
      << "substeps" << YAML::Value << solver.substeps << YAML::Key << "stretch_iterations" << YAML::Value
      << solver.stretch_iterations;
  emitMethodConfigs(out, solver);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void readSolverSetting(const std::string& path, SolverConfig& solver) {
  const YAML::Node root = loadYamlFile(path, "dataset solver setting");
  if (!root.IsMap()) throw FileError(path + ": not a map of solver settings");
  SolverConfig c = solver;
  try {
    for (const auto& kv : root) {
      const std::string key = kv.first.as<std::string>();
      if (key == "method") c.method = parseSolverMethod(kv.second.as<std::string>());
      else if (key == "substeps") c.substeps = kv.second.as<int>();
      else if (key == "stretch_iterations") c.stretch_iterations = kv.second.as<int>();
      else if (!readMethodConfigKey(key, kv.second, path, c)) throw FileError(path + ": unknown key '" + key + "'");
    }
    validateSolverConfig(c);
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": " + e.what());
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  solver = c;
}

SceneConfig loadDatasetScene(const std::string& dataset_dir, const std::string& scene_path,
                             const std::string& package_dir) {
  SceneConfig scene = loadScene(scene_path, package_dir);
  const std::string setting = dataset_dir + "/solver.yaml";
  if (std::filesystem::exists(setting)) readSolverSetting(setting, scene.solver);
  return scene;
}

SceneConfig sceneForSequence(const SceneConfig& base, const DatasetSequenceSpec& spec) {
  if (base.kind != SceneKind::kGarment) throw InputError(base.name + ": datasets of this kind need a garment scene");
  SceneConfig c = base;
  c.motion = spec.motion;
  c.procedural = spec.procedural;
  c.motion_start_s = spec.motion_start_s;
  c.motion_speed = spec.motion_speed;
  c.motion_mirrored = spec.mirrored;
  c.betas = spec.betas;
  if (!spec.joint_map.empty()) {
    const std::filesystem::path map(spec.joint_map);
    c.joint_map_path = map.has_parent_path() ? spec.joint_map
                                             : (std::filesystem::path(base.joint_map_path).parent_path() / map).string();
  }
  return c;
}

MultiPrecisionSequence divideGarment(const TriangleMesh& garment_rest, const std::vector<ClothSequence>& training,
                                     int skip_frames, const GarmentDatasetConfig& config,
                                     MultiPrecisionReport* report) {
  if (training.empty()) throw InputError("the division needs at least one training sequence");
  ClothSequence pooled;
  pooled.rest = garment_rest;
  pooled.scene = training.front().scene;
  pooled.fps = training.front().fps;
  std::vector<std::pair<int, int>> candidates;  // (sequence, frame) after the ramps
  for (size_t s = 0; s < training.size(); ++s) {
    if (training[s].rest.F != garment_rest.F) {
      throw InputError("training sequence " + std::to_string(s) + " is not on the garment's mesh");
    }
    const int first = training[s].first_motion_frame_recorded ? training[s].first_motion_frame : skip_frames;
    for (int f = first; f < static_cast<int>(training[s].frames.size()); ++f) candidates.emplace_back(s, f);
  }
  const int P = std::min<int>(config.division_samples, static_cast<int>(candidates.size()));
  if (P < 1) throw InputError("the training sequences have no frames after the ramp");
  for (int p = 0; p < P; ++p) {
    const auto [s, f] = candidates[static_cast<size_t>((p + 0.5) * candidates.size() / P)];
    pooled.frames.push_back(training[s].frames[f]);
  }
  MultiPrecisionConfig mpc = config.division;
  mpc.sampling.samples = P;
  mpc.sampling.interval_frames = 1;
  mpc.sampling.first_frame = 0;
  MultiPrecisionSequence mp = makeMultiPrecision(pooled, mpc, report);
  // One frame: the rest garment on the division (what the model binds to the body).
  MatrixX3fR rest;
  mp.mp_from_original.apply(garment_rest.V, rest);
  mp.sequence.frames = {rest};
  mp.sequence.poses.clear();
  return mp;
}

ClothSequence carryOntoDivision(const ClothSequence& original, const MultiPrecisionSequence& division) {
  if (original.rest.F != division.original.F) throw InputError("the sequence is not on the division's original mesh");
  ClothSequence out = original;
  out.rest = division.sequence.rest;
  for (size_t t = 0; t < original.frames.size(); ++t) division.mp_from_original.apply(original.frames[t], out.frames[t]);
  return out;
}

}  // namespace gp
