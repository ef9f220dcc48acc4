// Mesh utilities: the spatial order of points.

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/mesh/spatial_order.h"

namespace {

TEST(MortonOrder, IsAPermutationWhoseQuartersAreCompactRegions) {
  // Points of a 16 x 16 grid in a shuffled order: along the curve, each quarter of them is one quadrant of the
  // grid (a wrong order, the identity or a sort by one axis, gives quarters spread over the grid), and every
  // index appears once; a non-finite point does not break it.
  const int n = 16;
  std::vector<int> shuffled(n * n);
  std::iota(shuffled.begin(), shuffled.end(), 0);
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
  gp::MatrixX3dR X(n * n, 3);
  for (int k = 0; k < n * n; ++k) X.row(k) << shuffled[k] % n, shuffled[k] / n, 0.0;
  const std::vector<int> order = gp::mortonOrder(X);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < n * n; ++k) ASSERT_EQ(sorted[k], k);
  for (int q = 0; q < 4; ++q) {
    Eigen::RowVector3d lo = X.row(order[q * n * n / 4]), hi = lo;
    for (int k = q * n * n / 4; k < (q + 1) * n * n / 4; ++k) {
      lo = lo.cwiseMin(X.row(order[k]));
      hi = hi.cwiseMax(X.row(order[k]));
    }
    EXPECT_LE((hi - lo).maxCoeff(), n / 2 - 1) << "quarter " << q << " spans " << lo << " to " << hi;
  }
  // A non-finite point takes the low side; the others keep their order.
  X(5, 1) = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> with_nan = gp::mortonOrder(X);
  std::vector<int> rest_of = with_nan;
  rest_of.erase(std::remove(rest_of.begin(), rest_of.end(), 5), rest_of.end());
  std::vector<int> expected = order;
  expected.erase(std::remove(expected.begin(), expected.end(), 5), expected.end());
  EXPECT_EQ(rest_of, expected);
  std::sort(with_nan.begin(), with_nan.end());
  for (int k = 0; k < n * n; ++k) ASSERT_EQ(with_nan[k], k);
}

}  // namespace
