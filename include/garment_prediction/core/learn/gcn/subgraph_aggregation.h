#pragma once
// The aggregation g of eq. 12 as one fused kernel over the fixed-width subgraph table: out_r = sum_k w_rk * code_{n_rk}.
// Shared by the fused inference (gcn_model.h) and, wrapped as an autograd function, by training; its transpose is
// the backward pass. Gathers through LibTorch's indexing ops cost hundreds of ms per layer at batch 1 here
// (design.md, platform notes); this loop costs about a millisecond.

#include <cstdint>

namespace gp {

/// out (rows x C, row-major) for rows [row_begin, row_end) of a table of width p: node (rows x p) indexes rows of
/// `code` (any rows x C), weight (rows x p).
void aggregateSubgraphs(const float* code, int C, const int32_t* node, const float* weight, int p, int row_begin,
                        int row_end, float* out);

/// The transpose on channels [ch_begin, ch_end): grad_code[n_rk] += w_rk * grad_out_r for every row r < rows.
/// grad_code must be zeroed by the caller. Disjoint channel ranges can run on different threads.
void aggregateSubgraphsTransposed(const float* grad_out, int C, const int32_t* node, const float* weight, int p,
                                  int rows, int ch_begin, int ch_end, float* grad_code);

}  // namespace gp
