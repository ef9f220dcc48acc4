#include "garment_prediction/core/learn/dataset/gcn_dataset.h"

#include <array>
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

BodyFrameMaker::BodyFrameMaker(std::shared_ptr<const BodyModel> body_model, const TriangleMesh& garment_rest,
                               const Betas& betas)
    : body_(std::make_unique<SmplBody>(std::move(body_model))) {
  body_->setShape(betas);
  skinner_ = std::make_unique<GarmentSkinner>(*body_, garment_rest);
}

void BodyFrameMaker::make(const SmplPose& pose, BodyFrame& out) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  makeBodyFrame(*skinner_, pose, out);
}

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
  GcnSequence s;
  s.spec = spec;
  s.poses = seq.poses;
  s.body = std::make_shared<const BodyFrameMaker>(data.body_model, data.garment, spec.betas);
  s.first_motion_frame = original.first_motion_frame;
  s.first_motion_frame_recorded = original.first_motion_frame_recorded;
  try {
    const YAML::Node scene = YAML::Load(original.scene_yaml);
    if (scene["arm_clearance_m"]) s.limbs.arm_m = scene["arm_clearance_m"].as<double>();
    if (scene["leg_clearance_m"]) s.limbs.leg_m = scene["leg_clearance_m"].as<double>();
  } catch (const YAML::Exception& e) {
    throw FileError(path + ": its scene_yaml does not parse (" + std::string(e.what()) + ")");
  }
  s.physics = seq.frames;
  if (data.multiprecision && spec.validation) s.original_physics = original.frames;
  return s;
}

void rolloutGcn(const GcnModel& model, const GcnDataset& data, const GcnSequence& seq, int first_frame,
                std::vector<MatrixX3fR>& X_out, int threads, bool teacher_forcing) {
  const int n = static_cast<int>(model.garment_rest.V.rows()), T = seq.frames();
  if (first_frame < 0 || first_frame >= T || (first_frame == 0 && teacher_forcing)) {
    throw InputError("rollout: first frame " + std::to_string(first_frame) + " of " + std::to_string(T) +
                     (teacher_forcing ? " with teacher forcing (needs a frame before)" : ""));
  }
  if (seq.physics.front().rows() != n) throw InputError("rollout: the model and the sequence have different meshes");
  GcnWorkspace ws(model);
  MatrixXfR Xg(n, kGcnGarmentFeatures), Xj(kNumJoints, kGcnJointFeatures);
  Eigen::VectorXf Xh(gcnHistoryInputs(model.config));
  // The body frames of t - 1, t and t + 1, made as the rollout reaches them; those of the history's lags when asked.
  std::array<BodyFrame, 3> frames;
  std::vector<BodyFrame> past;
  const auto frameAt = [&](int t) -> BodyFrame& { return frames[(t % 3 + 3) % 3]; };
  seq.bodyFrame(std::max(0, first_frame - 1), frameAt(first_frame - 1));
  seq.bodyFrame(first_frame, frameAt(first_frame));
  // Frame 0 is the run-time start (GcnPredictor::start): the skinned garment, at rest (no velocity into it).
  const bool start = first_frame == 0;
  MatrixX3fR r_cur = MatrixX3fR::Zero(n, 3), r_prev = MatrixX3fR::Zero(n, 3), dr(n, 3), X;
  if (!start) {
    seq.residual(first_frame, frameAt(first_frame), r_cur);
    seq.residual(first_frame - 1, frameAt(first_frame - 1), r_prev);
  }
  X_out.clear();
  X_out.push_back(start ? frameAt(0).skinned_m : seq.physics[first_frame]);
  for (int t = first_frame; t + 1 < T; ++t) {
    seq.bodyFrame(t + 1, frameAt(t + 1));
    if (teacher_forcing) {
      seq.residual(t, frameAt(t), r_cur);
      seq.residual(t - 1, frameAt(t - 1), r_prev);
    }
    const BodyFrame& before = frameAt(std::max(0, t - 1));
    garmentFeatures(before, frameAt(t), frameAt(t + 1), r_cur, r_prev, data.rest_relative, data.fps, Xg.data(), 0, n);
    jointFeatures(before, frameAt(t), frameAt(t + 1), data.fps, Xj.data());
    if (Xh.size()) historyFeatures(seq, t + 1, frameAt(t + 1), model.config.history_lags, past, Xh.data());
    gcnForward(model, Xg.data(), Xj.data(), frameAt(t + 1).betas.data(), Xh.data(), ws, dr.data(), threads);
    r_prev = r_cur;
    advanceState(model, r_prev, dr, r_cur);
    positionsFromResidual(frameAt(t + 1), r_cur, X);
    X_out.push_back(X);
  }
}

void historyFeatures(const GcnSequence& seq, int next, const BodyFrame& at_next, const std::vector<int>& lags,
                     std::vector<BodyFrame>& past, float* X_out) {
  const int n = static_cast<int>(std::min<size_t>(lags.size(), kGcnMaxHistoryLags));
  past.resize(n);
  const JointsF* joints[kGcnMaxHistoryLags];
  for (int l = 0; l < n; ++l) {
    seq.bodyFrame(std::max(0, next - lags[l]), past[l]);
    joints[l] = &past[l].joints_m;
  }
  historyFeatures(at_next, joints, n, X_out);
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
