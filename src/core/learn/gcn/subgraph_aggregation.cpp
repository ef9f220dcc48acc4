#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"

#include <algorithm>
#include <cstddef>

#include <Eigen/Core>

namespace gp {

namespace {
template <int kC>
void aggregateFixed(const float* code, const int32_t* node, const float* weight, int p, int row_begin, int row_end,
                    float* out) {
  // Four partial sums: with one accumulator each neighbour waits for the previous FMA.
  using Vec = Eigen::Matrix<float, kC, 1>;
  const auto row = [code](int32_t i) { return Eigen::Map<const Vec, Eigen::Unaligned>(code + static_cast<size_t>(i) * kC); };
  for (int r = row_begin; r < row_end; ++r) {
    const int32_t* n = node + static_cast<size_t>(r) * p;
    const float* w = weight + static_cast<size_t>(r) * p;
    Vec a0 = Vec::Zero(), a1 = Vec::Zero(), a2 = Vec::Zero(), a3 = Vec::Zero();
    int k = 0;
    for (; k + 4 <= p; k += 4) {
      a0.noalias() += w[k] * row(n[k]);
      a1.noalias() += w[k + 1] * row(n[k + 1]);
      a2.noalias() += w[k + 2] * row(n[k + 2]);
      a3.noalias() += w[k + 3] * row(n[k + 3]);
    }
    for (; k < p; ++k) a0.noalias() += w[k] * row(n[k]);
    Eigen::Map<Vec, Eigen::Unaligned>(out + static_cast<size_t>(r) * kC) = (a0 + a1) + (a2 + a3);
  }
}
}  // namespace

void aggregateSubgraphs(const float* code, int C, const int32_t* node, const float* weight, int p, int row_begin,
                        int row_end, float* out) {
  // Widths known at compile time keep the accumulator in registers.
  switch (C) {
    case 8: return aggregateFixed<8>(code, node, weight, p, row_begin, row_end, out);
    case 16: return aggregateFixed<16>(code, node, weight, p, row_begin, row_end, out);
    case 32: return aggregateFixed<32>(code, node, weight, p, row_begin, row_end, out);
    default: break;
  }
  for (int r = row_begin; r < row_end; ++r) {
    float* acc = out + static_cast<size_t>(r) * C;
    std::fill(acc, acc + C, 0.0f);
    const int32_t* n = node + static_cast<size_t>(r) * p;
    const float* w = weight + static_cast<size_t>(r) * p;
    for (int k = 0; k < p; ++k) {
      const float* h = code + static_cast<size_t>(n[k]) * C;
      for (int ch = 0; ch < C; ++ch) acc[ch] += w[k] * h[ch];
    }
  }
}

void aggregateSubgraphsTransposed(const float* grad_out, int C, const int32_t* node, const float* weight, int p,
                                  int rows, int ch_begin, int ch_end, float* grad_code) {
  for (int r = 0; r < rows; ++r) {
    const float* g = grad_out + static_cast<size_t>(r) * C;
    const int32_t* n = node + static_cast<size_t>(r) * p;
    const float* w = weight + static_cast<size_t>(r) * p;
    for (int k = 0; k < p; ++k) {
      float* h = grad_code + static_cast<size_t>(n[k]) * C;
      for (int ch = ch_begin; ch < ch_end; ++ch) h[ch] += w[k] * g[ch];
    }
  }
}

}  // namespace gp
