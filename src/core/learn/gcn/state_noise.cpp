#include "state_noise.h"

#include <cmath>
#include <string>

#include "garment_prediction/core/util/error.h"

namespace gp {

StateNoise::StateNoise(const MatrixX3dR& rest, const StateNoiseConfig& config)
    : rest_(rest), config_(config), iid_(0.0f, static_cast<float>(config.iid_m)) {
  if (!(config.iid_m >= 0) || !(config.smooth_m >= 0)) throw InputError("state noise: a std is negative or NaN");
  if (!(config.radius_m > 0) || config.blobs < 1) {
    throw InputError("state noise: the smooth field needs a positive radius and at least one blob (radius " +
                     std::to_string(config.radius_m) + " m, " + std::to_string(config.blobs) + " blobs)");
  }
  if (rest.rows() == 0) throw InputError("state noise: the garment has no vertices");
}

void StateNoise::add(std::mt19937& rng, MatrixX3fR& cur, MatrixX3fR& prev) {
  if (cur.rows() != rest_.rows() || prev.rows() != rest_.rows()) {
    throw InputError("state noise: " + std::to_string(cur.rows()) + " and " + std::to_string(prev.rows()) +
                     " state rows for a garment of " + std::to_string(rest_.rows()) + " vertices");
  }
  for (MatrixX3fR* r : {&cur, &prev}) {
    for (Eigen::Index k = 0; k < r->size(); ++k) r->data()[k] += iid_(rng);
  }
  if (config_.smooth_m <= 0.0) return;
  std::uniform_int_distribution<Eigen::Index> vertex(0, rest_.rows() - 1);
  std::normal_distribution<double> offset(0.0, config_.smooth_m);
  const double inv_two_r2 = 1.0 / (2.0 * config_.radius_m * config_.radius_m);
  MatrixX3dR field = MatrixX3dR::Zero(rest_.rows(), 3);
  for (int b = 0; b < config_.blobs; ++b) {
    const Eigen::RowVector3d centre = rest_.row(vertex(rng));
    const Eigen::RowVector3d o(offset(rng), offset(rng), offset(rng));
    const Eigen::VectorXd w = ((rest_.rowwise() - centre).rowwise().squaredNorm() * -inv_two_r2).array().exp();
    field += w * o;
  }
  cur += field.cast<float>();
  prev += field.cast<float>();
}

}  // namespace gp
