#include "garment_prediction/core/learn/sr/sr_predictor.h"

#include <chrono>
#include <cmath>

#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/learn/gcn/gcn_model.h"
#include "garment_prediction/core/learn/sr/square_parameterization.h"

namespace gp {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

SrPredictor::SrPredictor(SrModel model, const SrPredictorConfig& config)
    : model_(std::move(model)),
      config_(config),
      smoother_(imageFaces(model_.fineSide()), model_.fineSide() * model_.fineSide()),
      fine_F_(imageFaces(model_.fineSide())) {
  if (!(config_.max_gap_s > 0)) throw InputError("sr predictor: max_gap_s must be positive");
  if (config_.threads < 1) throw InputError("sr predictor: threads must be at least 1");
  if (config_.smoothing.iterations < 0 || !(config_.smoothing.range_sigma_m > 0)) {
    throw InputError("sr predictor: smoothing needs iterations >= 0 and a positive sigma");
  }
  window_.resize(model_.config().frames);
  images_.resize(model_.config().frames);
}

void SrPredictor::rebuildSampler(const MatrixX3fR& V, const MatrixX3iR& F) {
  const int n = model_.coarseSide();
  const TriangleMesh grid = makeGrid(n, n, 1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                     Eigen::Vector3d::UnitY());
  if (V.rows() == n * n && F.rows() == grid.F.rows() && F == grid.F) {
    sampler_ = makeImageSampler(gridUv(n, n), F, n);
    stretch_ = 1.0;
  } else {
    const TriangleMesh mesh{V.cast<double>(), F};
    ParameterizationReport report;
    const MatrixX2dR uv = squareParameterization(mesh, ParameterizationMethod::kIterativeAuthalic, &report);
    sampler_ = makeImageSampler(uv, F, n);
    stretch_ = report.l2_stretch;
  }
}

SrPredictor::Outcome SrPredictor::push(const MatrixX3fR& V, const MatrixX3iR& F, int64_t stamp_ns, std::string* reason,
                                       bool predict) {
  auto say = [reason](const std::string& why) {
    if (reason) *reason = why;
  };
  if (!V.allFinite()) {
    say("non-finite coarse positions");
    return Outcome::kRejected;
  }
  bool restarted = false;
  const uint64_t topo = topologyHash(TriangleMesh{MatrixX3dR(), F}) ^ static_cast<uint64_t>(V.rows());
  if (V.rows() != num_vertices_ || topo != topology_) {
    if (F.rows() == 0 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) {
      say("faces index outside the " + std::to_string(V.rows()) + " vertices");
      return Outcome::kRejected;
    }
    const bool first = num_vertices_ < 0;
    try {
      rebuildSampler(V, F);
    } catch (const InputError& e) {
      say(std::string("coarse mesh unusable: ") + e.what());
      return Outcome::kRejected;
    }
    if (!first) say("the coarse mesh changed (" + std::to_string(num_vertices_) + " -> " + std::to_string(V.rows()) + " vertices)");
    num_vertices_ = static_cast<int>(V.rows());
    topology_ = topo;
    count_ = 0;
    restarted = !first;
  } else if (count_ > 0) {
    const double dt = 1e-9 * static_cast<double>(stamp_ns - frameAt(count_ - 1).stamp_ns);
    if (dt <= 0) {
      say("stamp went backwards or repeated (" + std::to_string(dt) + " s)");
      count_ = 0;
      restarted = true;
    } else if (dt > config_.max_gap_s) {
      say("gap of " + std::to_string(dt) + " s in the stream");
      count_ = 0;
      restarted = true;
    }
  }
  auto t0 = std::chrono::steady_clock::now();
  // Into the next slot of the ring; a full ring overwrites its oldest frame.
  const int size = static_cast<int>(window_.size());
  if (count_ == 0) head_ = 0;
  Frame& frame = window_[(head_ + count_) % size];
  if (count_ < size) {
    ++count_;
  } else {
    head_ = (head_ + 1) % size;
  }
  frame.stamp_ns = stamp_ns;
  sampleImage(sampler_, V, frame.image);
  const double sampling_ms = msSince(t0);
  if (count_ < size) return restarted ? Outcome::kRestarted : Outcome::kFilling;
  if (!predict) return Outcome::kWindowed;

  for (int k = 0; k < size; ++k) images_[k] = &frameAt(k).image;
  t0 = std::chrono::steady_clock::now();
  model_.predict(images_, fine_image_, config_.threads);
  timings_.prediction_ms = msSince(t0);
  t0 = std::chrono::steady_clock::now();
  imageVertices(fine_image_, model_.fineSide(), out_);
  if (!out_.allFinite()) {
    say("the network produced non-finite positions (last good mesh kept)");
    return Outcome::kRejected;
  }
  smoother_.apply(out_, config_.smoothing);
  fine_V_.swap(out_);
  timings_.reconstruction_ms = msSince(t0);
  timings_.sampling_ms = sampling_ms;
  fine_stamp_ns_ = frameAt(model_.referenceFrame()).stamp_ns;
  has_output_ = true;
  return Outcome::kPredicted;
}

}  // namespace gp
