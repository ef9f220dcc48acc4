// The state noise of a GCN that feeds on its own state (src/core/learn/gcn/state_noise.h): the noise per vertex as
// it always was drawn, and the smooth field, one for both frames and smooth over the rest garment.

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/util/error.h"
#include "state_noise.h"

namespace {

using gp::MatrixX3dR;
using gp::MatrixX3fR;

/// A 40 x 40 grid of 1 cm spacing in the x-y plane.
MatrixX3dR grid() {
  MatrixX3dR V(1600, 3);
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) V.row(i * 40 + j) << 0.01 * i, 0.01 * j, 0.0;
  }
  return V;
}

// Fails if the iid noise is drawn in another order, e.g. r(t) and r(t-1) interleaved (a trained recipe without
// the smooth field would no longer draw what it drew, and retrain to other weights).
TEST(StateNoise, WithoutTheSmoothFieldItDrawsThePerVertexNoiseAsTheTrainerAlwaysDid) {
  const MatrixX3dR rest = grid();
  gp::StateNoise noise(rest, {0.004, 0.0, 0.15, 8});
  std::mt19937 rng(7), reference_rng(7);
  std::normal_distribution<float> reference(0.0f, 0.004f);
  for (int call = 0; call < 3; ++call) {
    MatrixX3fR cur = MatrixX3fR::Constant(rest.rows(), 3, 1.0f), prev = MatrixX3fR::Zero(rest.rows(), 3);
    noise.add(rng, cur, prev);
    for (MatrixX3fR* r : {&cur, &prev}) {
      const float base = r == &cur ? 1.0f : 0.0f;
      for (int k = 0; k < r->size(); ++k) ASSERT_EQ(r->data()[k], base + reference(reference_rng)) << k;
    }
  }
}

// Fails if the field differs between r(t) and r(t-1) (it would read as a velocity), if it is drawn per vertex (not
// smooth), or if it is missing or far larger than its std.
TEST(StateNoise, TheSmoothFieldIsOneForBothFramesAndSmoothOverTheRestGarment) {
  const MatrixX3dR rest = grid();
  gp::StateNoise noise(rest, {0.0, 0.03, 0.1, 4});
  std::mt19937 rng(3);
  double mean_norm = 0.0, mean_step = 0.0;
  for (int draw = 0; draw < 20; ++draw) {
    MatrixX3fR cur = MatrixX3fR::Zero(rest.rows(), 3), prev = cur;
    noise.add(rng, cur, prev);
    ASSERT_EQ(cur, prev);
    mean_norm += cur.rowwise().norm().mean() / 20;
    // Neighbours 1 cm apart, a tenth of the blobs' spread.
    for (int i = 0; i + 1 < 40; ++i) {
      for (int j = 0; j < 40; ++j) mean_step += (cur.row((i + 1) * 40 + j) - cur.row(i * 40 + j)).norm() / (20 * 39 * 40);
    }
  }
  EXPECT_GT(mean_norm, 0.01);
  EXPECT_LT(mean_norm, 0.2);
  EXPECT_LT(mean_step, 0.1 * mean_norm);
}

TEST(StateNoise, RefusesABadConfigAndStatesOfAnotherGarment) {
  const MatrixX3dR rest = grid();
  EXPECT_THROW(gp::StateNoise(rest, {-1.0, 0.0, 0.15, 8}), gp::InputError);
  EXPECT_THROW(gp::StateNoise(rest, {0.0, 0.01, 0.0, 8}), gp::InputError);
  EXPECT_THROW(gp::StateNoise(rest, {0.0, 0.01, 0.15, 0}), gp::InputError);
  gp::StateNoise noise(rest, {0.001, 0.01, 0.15, 8});
  std::mt19937 rng(1);
  MatrixX3fR cur = MatrixX3fR::Zero(10, 3), prev = cur;
  EXPECT_THROW(noise.add(rng, cur, prev), gp::InputError);
}

}  // namespace
