#include "garment_prediction/core/learn/gcn/packed_dense.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

// GCC's vector extension: one AVX register when built for an AVX machine (GP_NATIVE), two SSE registers otherwise;
// a single source for both.
typedef float Lanes __attribute__((vector_size(kPackedLanes * sizeof(float))));

inline Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store(float* p, Lanes v) { std::memcpy(p, &v, sizeof v); }

constexpr int kMaxTile = 6;  ///< output vectors per pass: R rows x kMaxTile accumulators stay in 16 registers

/// Rows [r, r + R), output vectors [v0, v0 + NV): R x NV accumulators, R broadcasts and one weight vector live.
template <int NV, int R>
void tile(const PackedDense& l, const DenseInput* in, int n_in, int r, int v0, const float* bias,
          const float* row_bias, float* Y, int ld_y, bool activate, float slope) {
  const int col0 = v0 * kPackedLanes;
  Lanes acc[R][NV];
  for (int i = 0; i < R; ++i) {
    for (int v = 0; v < NV; ++v) {
      acc[i][v] = load(bias + col0 + v * kPackedLanes);
      if (row_bias) acc[i][v] += load(row_bias + static_cast<size_t>(r + i) * l.padded + col0 + v * kPackedLanes);
    }
  }
  const float* w = l.Wt.data() + col0;
  for (int s = 0; s < n_in; ++s) {
    const DenseInput& d = in[s];
    const float* x[R];
    for (int i = 0; i < R; ++i) x[i] = d.X + static_cast<size_t>(r + i) * d.ld;
    for (int k = 0; k < d.count; ++k, w += l.padded) {
      const int c = d.cols ? d.cols[k] : k;
      float xb[R];
      for (int i = 0; i < R; ++i) xb[i] = x[i][c];
      for (int v = 0; v < NV; ++v) {
        const Lanes wv = load(w + v * kPackedLanes);
        for (int i = 0; i < R; ++i) acc[i][v] += xb[i] * wv;
      }
    }
  }
  for (int i = 0; i < R; ++i) {
    float* y = Y + static_cast<size_t>(r + i) * ld_y;
    for (int v = 0; v < NV; ++v) {
      if (activate) {
        const Lanes s = acc[i][v] * slope;
        acc[i][v] = acc[i][v] > s ? acc[i][v] : s;
      }
    }
    if (ld_y >= l.padded) {
      for (int v = 0; v < NV; ++v) store(y + col0 + v * kPackedLanes, acc[i][v]);
    } else {
      // A narrow output (the decoder's 3): only the layer's own columns.
      float buf[NV * kPackedLanes];
      for (int v = 0; v < NV; ++v) store(buf + v * kPackedLanes, acc[i][v]);
      const int n = std::min(NV * kPackedLanes, l.outputs - col0);
      std::copy(buf, buf + n, y + col0);
    }
  }
}

template <int NV>
void tileRows(const PackedDense& l, const DenseInput* in, int n_in, int r0, int r1, int v0, const float* bias,
              const float* row_bias, float* Y, int ld_y, bool activate, float slope) {
  // As many rows at once as the registers allow: fewer output vectors, more rows sharing each weight load.
  constexpr int R = 14 / (NV + 1);
  int r = r0;
  for (; r + R <= r1; r += R) tile<NV, R>(l, in, n_in, r, v0, bias, row_bias, Y, ld_y, activate, slope);
  for (; r < r1; ++r) tile<NV, 1>(l, in, n_in, r, v0, bias, row_bias, Y, ld_y, activate, slope);
}

}  // namespace

PackedDense packDense(const MatrixXfR& W, const Eigen::VectorXf& b, const std::vector<int>& columns,
                      const Eigen::VectorXf& out_scale) {
  if (b.size() != W.rows() || (out_scale.size() != 0 && out_scale.size() != W.rows())) {
    throw InputError("packDense: bias or output scale does not match the layer's " + std::to_string(W.rows()) +
                     " outputs");
  }
  for (int col : columns) {
    if (col < 0 || col >= W.cols()) {
      throw InputError("packDense: column " + std::to_string(col) + " outside the layer's " +
                       std::to_string(W.cols()) + " inputs");
    }
  }
  PackedDense l;
  l.inputs = static_cast<int>(columns.size());
  l.outputs = static_cast<int>(W.rows());
  l.padded = (l.outputs + kPackedLanes - 1) / kPackedLanes * kPackedLanes;
  l.Wt.assign(static_cast<size_t>(l.inputs) * l.padded, 0.0f);
  l.b.assign(l.padded, 0.0f);
  for (int o = 0; o < l.outputs; ++o) {
    const float s = out_scale.size() ? out_scale[o] : 1.0f;
    l.b[o] = s * b[o];
    for (int k = 0; k < l.inputs; ++k) {
      l.Wt[static_cast<size_t>(k) * l.padded + o] = s * W(o, columns[k]);
    }
  }
  return l;
}

void denseForward(const PackedDense& l, const DenseInput* inputs, int n_inputs, int r0, int r1, const float* bias,
                  const float* row_bias, float* Y, int ld_y, bool activate, float slope) {
  if (!bias) bias = l.b.data();
  const int vectors = l.padded / kPackedLanes;
  for (int v0 = 0; v0 < vectors; v0 += kMaxTile) {
    switch (std::min(kMaxTile, vectors - v0)) {
      case 1: tileRows<1>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
      case 2: tileRows<2>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
      case 3: tileRows<3>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
      case 4: tileRows<4>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
      case 5: tileRows<5>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
      default: tileRows<6>(l, inputs, n_inputs, r0, r1, v0, bias, row_bias, Y, ld_y, activate, slope); break;
    }
  }
}

}  // namespace gp
