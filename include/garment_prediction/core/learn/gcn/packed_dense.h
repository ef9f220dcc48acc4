#pragma once
// A dense layer packed for the fused pass (gcn_model.h): many rows at batch 1 through a narrow layer (9-48 inputs,
// 3-48 outputs). The weights are stored transposed with the outputs padded to whole 8-float vectors, the inputs
// come as up to a few runs of columns of other buffers (so a decoder reads its inputs where they lie, and a column
// the layer ignores is never read), and the bias, a per-row bias and the Leaky ReLU are applied in the same pass
// over the rows. Eigen's GEMM at these shapes repacked both operands on every call and zero-filled its output
// before adding to it: about a quarter of the products' time in perf of gp eval.

#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/learn/gcn/gcn_features.h"

namespace gp {

constexpr int kPackedLanes = 8;  ///< floats per vector (AVX); outputs are padded to a multiple of it

struct PackedDense {
  int inputs = 0;        ///< columns read, over all the runs of input
  int outputs = 0;       ///< the layer's outputs
  int padded = 0;        ///< outputs rounded up to kPackedLanes: the row stride of a padded output buffer
  std::vector<float> Wt; ///< inputs x padded: row k holds input k's weight to every output (0 in the padding)
  std::vector<float> b;  ///< padded (0 in the padding)
};

/// One run of input columns: row r is X + r * ld; `cols` (if not null) names the `count` columns read, in order,
/// else they are the first `count`.
struct DenseInput {
  const float* X = nullptr;
  int ld = 0;
  int count = 0;
  const int* cols = nullptr;
};

/// Packs W (out x in) and b, reading W's columns `columns` in that order (the order the runs of input give them),
/// each output row k scaled by out_scale[k] (empty: 1).
PackedDense packDense(const MatrixXfR& W, const Eigen::VectorXf& b, const std::vector<int>& columns,
                      const Eigen::VectorXf& out_scale = Eigen::VectorXf());

/// Rows [r0, r1): Y_r = act(sum over the runs of x_r W^T + bias + row_bias_r), act the Leaky ReLU
/// max(y, slope y) when `activate` (slope < 1). `bias` (l.padded; null: l.b) replaces the layer's bias, e.g. with
/// a per-frame term folded in; `row_bias` (rows x l.padded, indexed by the absolute row; may be null) adds per row.
/// Y_r is Y + r * ld_y; with ld_y >= l.padded the whole padded row is written (the padding stays 0 only without a
/// row bias there), else exactly l.outputs values. Allocates nothing.
void denseForward(const PackedDense& l, const DenseInput* inputs, int n_inputs, int r0, int r1, const float* bias,
                  const float* row_bias, float* Y, int ld_y, bool activate, float slope);

}  // namespace gp
