#pragma once
// Garment datasets for the subgraph GCN (paper sec. 4.1): physics sequences of one garment on the mannequin over a
// plan of motions and body shapes, split by sequence into training and validation, and the garment's
// multi-precision division built once from the training sequences and shipped beside the model.
//
// A dataset directory holds
//   plan.yaml               the sequences (name, motion, procedural parameters, betas, split), as generated
//   <name>.h5               one physics sequence on the original garment (cloth_sequence.h), per plan entry
//   division.h5             the division (multiprecision_sequence.h layout; its one frame is the garment's rest
//                           pose on the zero-shape body, so the multi-precision mesh is in the body's rest frame)
//   solver.yaml             the solver setting every sequence was simulated with (solverSettingYaml); datasets
//                           made before it have the garment scene's

#include <functional>
#include <string>
#include <vector>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/scene_run.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"

namespace gp {

struct DatasetSequenceSpec {
  std::string name;              ///< file stem, unique in the plan
  std::string motion;            ///< BVH path or procedural:<kind>
  ProceduralConfig procedural;   ///< for procedural motions (seed, intensity, cycle)
  double motion_start_s = 0.0;   ///< where in the motion the sequence starts (SceneConfig::motion_start_s) [s]
  /// A BVH's joint map: a file name in the directory of the scene's own map (config/joint_maps), or a path; empty:
  /// the scene's (CMU's).
  std::string joint_map;
  double motion_speed = 1.0;     ///< the motion played this many times as fast (SceneConfig::motion_speed)
  bool mirrored = false;         ///< the motion mirrored left for right (SceneConfig::motion_mirrored)
  Betas betas = Betas::Zero();   ///< body shape of the whole sequence
  bool validation = false;       ///< split by sequence: never trained on
};

struct GarmentDatasetConfig {
  int motion_frames = 200;       ///< frames simulated after the scene's ramp from the rest pose (30 Hz)
  /// Holds 01_01.bvh (training), 01_03.bvh and Boxing_Toes.bvh (validation), as Debian's assimp-testmodels does.
  std::string cmu_dir = "/usr/share/assimp/models/BVH";
  int division_samples = 40;     ///< P frames (eq. 7) drawn evenly from the training sequences for the division
  /// Body-shape variation: this many more rounds of ten training motions and three validation ones, each sequence
  /// on its own random body (variedBodyShape): what a model needs to dress a body it has not seen.
  int varied_shapes = 2;
  double varied_shape_range = 1.0;  ///< betas 0-2, 5 and 6 of the varied bodies, uniform in +- this [unitless]
  MultiPrecisionConfig division; ///< fractions and division settings (defaults as gp multiprecision)
};

/// The two body shapes of the plan (the paper's male and female models): betas 0-2 and 5-6 of the mannequin
/// (height, girth, torso, shoulders, hips) set apart by about one unit each. Index 0 or 1.
Betas datasetBodyShape(int index);

/// Body `index` of the plan's shape variation: betas 0-2, 5 and 6 uniform in [-range, range] (the two fixed shapes
/// lie inside +-1), the others 0; the same for the same index.
Betas variedBodyShape(int index, double range);

/// The default plan: training on procedural walks (two speeds), arm raises (two intensities), random motion
/// (nine seeds) and CMU 01_01 (windows from 0, 7 and 14 s; mirrored from 0 and 14 s; 1.5x as fast from 0 s and 0.7x
/// from 7 s); validation on CMU 01_03, two random seeds never trained on, and assimp's boxing capture (another
/// performer and skeleton, from 0 and 14 s; its own joint map): a whole capture source no training sequence comes
/// from. Every motion on both body shapes. Then config.varied_shapes rounds of a walk, an arm raise, three random
/// motions, the three CMU 01_01 windows, its first mirrored and its fast one (training) and CMU 01_03, random 101
/// and the boxing capture (validation), each sequence on its own body (variedBodyShape, drawn in plan order).
std::vector<DatasetSequenceSpec> defaultDatasetPlan(const GarmentDatasetConfig& config);

/// The plan as YAML text (plan.yaml), and back. parsePlan throws FileError naming the entry.
std::string planYaml(const std::vector<DatasetSequenceSpec>& plan);
std::vector<DatasetSequenceSpec> parsePlan(const std::string& yaml_text, const std::string& what);
/// A validation entry for a motion of the user's (gp eval --motion): `motion` a BVH path or procedural:<kind>
/// (`seed` for its random kind), from `start_s` for `motion_frames` frames after the ramp, on the body of `betas` (up
/// to kNumBetas, each finite within +-5; empty: datasetBodyShape(0)). Its name says what it is (the motion's
/// stem, then a hash of every setting), so another motion or shape is simulated anew and the same one is found
/// again. Throws InputError naming what is wrong (a missing file, an unknown kind, a beta).
DatasetSequenceSpec evaluationSequenceSpec(const std::string& motion, const std::string& joint_map, double start_s,
                                           int motion_frames, const std::vector<double>& betas, unsigned seed);

/// Reads and parses a plan file; throws FileError naming it if it is missing or malformed.
std::vector<DatasetSequenceSpec> loadPlan(const std::string& path);

/// solver.yaml's text: the method, substeps, iterations and every method's settings of `solver` (the settings that
/// change the cloth; thread counts do not; the form of solver_config_yaml.h).
std::string solverSettingYaml(const SolverConfig& solver);
/// Reads a solver.yaml into those fields of `solver`, this form or the flat keys of datasets made before the solver
/// had one Config per method (hold_pinched, coarse_correction, anderson_window); throws FileError naming the file
/// and key if it is malformed or its setting invalid (validateSolverConfig).
void readSolverSetting(const std::string& path, SolverConfig& solver);
/// The garment scene a dataset's physics was simulated with: `scene_path` (loadScene) with the setting of the
/// dataset's solver.yaml where it has one.
SceneConfig loadDatasetScene(const std::string& dataset_dir, const std::string& scene_path,
                             const std::string& package_dir);

/// The scene of one plan entry: `base` (the garment's scene file) with its motion, joint map, shape and procedural
/// parameters.
SceneConfig sceneForSequence(const SceneConfig& base, const DatasetSequenceSpec& spec);


/// The division of a garment from its training sequences: P frames drawn evenly from them all (from each one's
/// first_motion_frame; skip_frames for a file made before the marker), the
/// degree (eq. 7) and thresholds on those, the division of `garment_rest` (the garment in the body's rest pose; its
/// topology must be the sequences'). The result's single frame is `garment_rest` carried onto the division.
MultiPrecisionSequence divideGarment(const TriangleMesh& garment_rest, const std::vector<ClothSequence>& training,
                                     int skip_frames, const GarmentDatasetConfig& config,
                                     MultiPrecisionReport* report = nullptr);

/// A sequence carried onto the division (every frame through mp_from_original; poses kept).
ClothSequence carryOntoDivision(const ClothSequence& original, const MultiPrecisionSequence& division);

}  // namespace gp
