#include "garment_prediction/core/mesh/spatial_order.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

namespace gp {
namespace {

/// The 10 low bits of v spread to every third bit.
uint32_t spreadBits(uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

}  // namespace

std::vector<int> mortonOrder(const MatrixX3dR& X) {
  const int n = static_cast<int>(X.rows());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  // The cube from the finite coordinates' low corner, as wide as their largest extent.
  double lo[3], extent = 1e-12;
  for (int a = 0; a < 3; ++a) {
    double low = std::numeric_limits<double>::infinity(), high = -low;
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(X(i, a))) low = std::min(low, X(i, a)), high = std::max(high, X(i, a));
    }
    lo[a] = low <= high ? low : 0.0;
    if (low <= high) extent = std::max(extent, high - low);
  }
  std::vector<uint32_t> code(n);
  for (int i = 0; i < n; ++i) {
    uint32_t c = 0;
    for (int a = 0; a < 3; ++a) {
      const double u = (X(i, a) - lo[a]) / extent;
      const double t = std::isfinite(u) ? std::clamp(u, 0.0, 1.0) : 0.0;
      c |= spreadBits(static_cast<uint32_t>(t * 1023.0)) << a;
    }
    code[i] = c;
  }
  const double lowest = -std::numeric_limits<double>::infinity();
  // Ties (points in one cell) by position, so the order does not depend on the points' own order unless two
  // coincide.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (code[a] != code[b]) return code[a] < code[b];
    for (int k = 0; k < 3; ++k) {
      const double xa = std::isfinite(X(a, k)) ? X(a, k) : lowest, xb = std::isfinite(X(b, k)) ? X(b, k) : lowest;
      if (xa != xb) return xa < xb;
    }
    return a < b;
  });
  return order;
}

}  // namespace gp
