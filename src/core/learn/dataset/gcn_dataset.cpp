#include "garment_prediction/core/learn/dataset/gcn_dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/learn/gcn/gcn_forward.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

GcnDataset loadGcnDataset(const std::string& dir, const GcnDatasetOptions& options) {
  GcnDataset d;
  d.dir = dir;
  d.multiprecision = options.multiprecision;
  const std::vector<DatasetSequenceSpec> plan = loadPlan(dir + "/plan.yaml");
  const MultiPrecisionSequence division = loadMultiPrecision(dir + "/division.h5");
  d.garment_name = division.sequence.scene;
  d.source_garment = division.original;
  d.fps = division.sequence.fps;
  if (options.multiprecision) {
    d.garment.V = division.sequence.frames.front().cast<double>();
    d.garment.F = division.sequence.rest.F;
    const Eigen::VectorXd share = division.original_from_mp.sourceShares();
    d.original_share = (share * (share.size() / share.sum())).cast<float>();
    d.original_from_mp = division.original_from_mp;
  } else {
    d.garment = division.original;
    d.original_share = Eigen::VectorXf::Ones(d.garment.V.rows());
  }
  d.body_model = std::make_shared<const BodyModel>(loadBodyModel(options.body_model_path));
  d.rest_relative = restRelativeToPelvis(*d.body_model, d.garment);
  if (options.split == GcnDatasetOptions::Split::kNone) return d;
  if (options.stride < 1) throw InputError("gcn dataset: stride must be at least 1");
  int in_split = 0;
  for (const DatasetSequenceSpec& spec : plan) {
    if (options.split == GcnDatasetOptions::Split::kValidation && !spec.validation) continue;
    if (options.split == GcnDatasetOptions::Split::kTraining && spec.validation) continue;
    if (in_split++ % options.stride != 0) continue;
    d.sequences.push_back(loadGcnSequence(dir + "/" + spec.name + ".h5", spec, d, division));
    const LimbClearance& limbs = d.sequences.back().limbs;
    if (d.sequences.size() == 1) d.limbs = limbs;
    if (limbs.arm_m != d.limbs.arm_m || limbs.leg_m != d.limbs.leg_m) {
      throw FileError(dir + "/" + spec.name + ".h5: its poses were opened otherwise than " +
                      d.sequences.front().spec.name + "'s (arm_clearance_m, leg_clearance_m of its scene)");
    }
  }
  if (d.sequences.empty()) throw FileError(dir + ": no sequences to load");
  return d;
}

GcnSequence loadGcnSequence(const std::string& path, const DatasetSequenceSpec& spec, const GcnDataset& data,
                            const MultiPrecisionSequence& division) {
  const ClothSequence original = loadSequence(path);
  if (original.poses.size() != original.frames.size() || original.frames.size() < 3) {
    throw FileError(path + ": needs at least 3 frames, each with its pose");
  }
  const ClothSequence seq = data.multiprecision ? carryOntoDivision(original, division) : original;
  SmplBody body(data.body_model);
  body.setShape(spec.betas);
  GarmentSkinner skinner(body, data.garment);  // bound at the template and carried to the shape, as the truth is
  GcnSequence s;
  s.spec = spec;
  s.poses = seq.poses;
  s.first_motion_frame = original.first_motion_frame;
  s.first_motion_frame_recorded = original.first_motion_frame_recorded;
  try {
    const YAML::Node scene = YAML::Load(original.scene_yaml);
    if (scene["arm_clearance_m"]) s.limbs.arm_m = scene["arm_clearance_m"].as<double>();
    if (scene["leg_clearance_m"]) s.limbs.leg_m = scene["leg_clearance_m"].as<double>();
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": its scene_yaml does not parse (" + std::string(e.what()) + ")");
  }
  s.body.resize(seq.frames.size());
  s.residual.resize(seq.frames.size());
  s.physics = seq.frames;
  if (data.multiprecision && spec.validation) s.original_physics = original.frames;
  for (size_t t = 0; t < seq.frames.size(); ++t) {
    makeBodyFrame(skinner, seq.poses[t], s.body[t]);
    residualFromPositions(s.body[t], seq.frames[t], s.residual[t]);
  }
  return s;
}

void rolloutGcn(const GcnModel& model, const GcnDataset& data, const GcnSequence& seq, int first_frame,
                std::vector<MatrixX3fR>& X_out, int threads, bool teacher_forcing) {
  const int n = static_cast<int>(model.garment_rest.V.rows()), T = seq.frames();
  if (first_frame < 0 || first_frame >= T || (first_frame == 0 && teacher_forcing)) {
    throw InputError("rollout: first frame " + std::to_string(first_frame) + " of " + std::to_string(T) +
                     (teacher_forcing ? " with teacher forcing (needs a frame before)" : ""));
  }
  if (seq.residual.front().rows() != n) throw InputError("rollout: the model and the sequence have different meshes");
  GcnWorkspace ws(model);
  MatrixXfR Xg(n, kGcnGarmentFeatures), Xj(kNumJoints, kGcnJointFeatures);
  Eigen::VectorXf Xh(gcnHistoryInputs(model.config));
  // Frame 0 is the run-time start (GcnPredictor::start): the skinned garment, at rest (no velocity into it).
  const bool start = first_frame == 0;
  MatrixX3fR r_cur = start ? MatrixX3fR::Zero(n, 3) : seq.residual[first_frame];
  MatrixX3fR r_prev = start ? MatrixX3fR::Zero(n, 3) : seq.residual[first_frame - 1], dr(n, 3), X;
  X_out.clear();
  X_out.push_back(start ? seq.body[0].skinned_m : seq.physics[first_frame]);
  for (int t = first_frame; t + 1 < T; ++t) {
    if (teacher_forcing) {
      r_cur = seq.residual[t];
      r_prev = seq.residual[t - 1];
    }
    const BodyFrame& before = seq.body[std::max(0, t - 1)];
    garmentFeatures(before, seq.body[t], seq.body[t + 1], r_cur, r_prev, data.rest_relative, data.fps, Xg.data(), 0, n);
    jointFeatures(before, seq.body[t], seq.body[t + 1], data.fps, Xj.data());
    if (Xh.size()) historyFeatures(seq.body, t + 1, model.config.history_lags, Xh.data());
    gcnForward(model, Xg.data(), Xj.data(), seq.body[t + 1].betas.data(), Xh.data(), ws, dr.data(), threads);
    r_prev = r_cur;
    advanceState(model, r_prev, dr, r_cur);
    positionsFromResidual(seq.body[t + 1], r_cur, X);
    X_out.push_back(X);
  }
}

double originalGarmentErrorM(const GcnDataset& data, const GcnSequence& seq, const std::vector<MatrixX3fR>& X,
                             int first_frame) {
  if (!data.multiprecision) return meanVertexDistance(X, seq.physics, first_frame);
  if (seq.original_physics.empty()) {
    throw InputError(seq.spec.name + ": no original-garment physics (only validation sequences keep it)");
  }
  std::vector<MatrixX3fR> back(X.size());
  for (size_t t = 0; t < X.size(); ++t) data.original_from_mp.apply(X[t], back[t]);
  return meanVertexDistance(back, seq.original_physics, first_frame);
}

double meanVertexDistance(const std::vector<MatrixX3fR>& a, const std::vector<MatrixX3fR>& b, size_t b_offset) {
  double sum = 0.0;
  long count = 0;
  for (size_t t = 0; t < a.size() && t + b_offset < b.size(); ++t) {
    sum += (a[t] - b[t + b_offset]).rowwise().norm().cast<double>().sum();
    count += a[t].rows();
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace gp
