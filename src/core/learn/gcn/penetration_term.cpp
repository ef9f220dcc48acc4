#include "penetration_term.h"

#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
constexpr double kReachM = 0.05;  // body parts within this of a vertex are its candidates
}

PenetrationTerm::PenetrationTerm(const GcnDataset& data, const GcnModel& model, double clearance_m)
    : data_(data), model_(model), clearance_m_(clearance_m), bodies_(data.sequences.size()) {
  if (!(clearance_m >= 0.0)) throw InputError("penetration clearance " + std::to_string(clearance_m) + " m (>= 0)");
}

PenetrationTerm::Body& PenetrationTerm::bodyOf(int sequence) {
  Body& b = bodies_.at(sequence);
  if (!b.body) {
    b.body = std::make_unique<SmplBody>(data_.body_model);
    b.body->setShape(data_.sequences[sequence].spec.betas);
    b.collider = makeBodyCollider(*b.body);
  }
  return b;
}

torch::Tensor PenetrationTerm::operator()(const torch::Tensor& pred, const std::vector<std::pair<int, int>>& frames,
                                          const std::vector<int32_t>& vertex, int rows_per_frame,
                                          const std::vector<const MatrixX3fR*>& r_cur, const torch::Tensor& weight) {
  const int rows = static_cast<int>(vertex.size());
  const torch::Tensor detached = pred.detach().contiguous();
  const Eigen::Map<const MatrixX3fR> P(detached.data_ptr<float>(), rows, 3);
  const Eigen::Vector3f scale = model_.output_scale;
  // Per row: the depth it lacks (0 where it has the clearance) and the gradient of its distance with respect to
  // the normalized output.
  std::vector<float> lack(rows, 0.0f), grad(static_cast<size_t>(rows) * 3, 0.0f);
  active_ = 0;
  X_.resize(rows_per_frame, 3);
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto [seq, t] = frames[f];
    data_.sequences[seq].bodyFrame(t, frame_);
    const BodyFrame& frame = frame_;
    for (int b = 0; b < rows_per_frame; ++b) {
      const int k = static_cast<int>(f) * rows_per_frame + b, v = vertex[k];
      Eigen::Vector3f r = P.row(k).transpose().cwiseProduct(scale);
      if (model_.config.delta_output) r += r_cur[f]->row(v).transpose();
      const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> R(frame.rotation.row(v).data());
      X_.row(b) = (frame.skinned_m.row(v).transpose() + R * r).cast<double>().transpose();
    }
    Body& body = bodyOf(seq);
    const auto skinning = body.body->skeleton(data_.sequences[seq].poses[t]).skinning;
    body.collider->setPose(skinning);
    body.collider->setPose(skinning);  // twice: the surface does not move
    body.collider->selectCandidates(X_, kReachM);
    for (int b = 0; b < rows_per_frame; ++b) {
      BodyContact contact;
      if (!body.collider->query(b, X_.row(b).transpose(), contact) || contact.pinched ||
          contact.distance_m >= clearance_m_) {
        continue;
      }
      const int k = static_cast<int>(f) * rows_per_frame + b, v = vertex[k];
      const Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>> R(frame.rotation.row(v).data());
      const Eigen::Vector3f n_local = R.transpose() * contact.normal.cast<float>();
      lack[k] = static_cast<float>(clearance_m_ - contact.distance_m);
      for (int a = 0; a < 3; ++a) grad[3 * static_cast<size_t>(k) + a] = n_local[a] * scale[a];
      ++active_;
    }
  }
  const torch::Tensor lack_t = torch::from_blob(lack.data(), {rows}).clone();
  const torch::Tensor grad_t = torch::from_blob(grad.data(), {rows, 3}).clone();
  // Its value is the lack at the detached prediction, its gradient minus the distance's.
  const torch::Tensor depth = lack_t - ((pred - detached) * grad_t).sum(1);
  return (depth * weight).mean();
}

}  // namespace gp
