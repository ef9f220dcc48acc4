#include "garment_prediction/core/body/sparse_weights.h"

#include <algorithm>
#include <numeric>

#include "garment_prediction/core/util/error.h"

namespace gp {

SparseWeights sparsifyWeights(const Eigen::MatrixXd& W) {
  if (W.cols() != kNumJoints) throw InputError("skinning weights have " + std::to_string(W.cols()) + " columns, expected 24");
  SparseWeights out;
  out.joint.setZero(W.rows(), kMaxInfluences);
  out.weight.setZero(W.rows(), kMaxInfluences);
  std::array<int, kNumJoints> order;
  for (int i = 0; i < W.rows(); ++i) {
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + kMaxInfluences, order.end(),
                      [&](int a, int b) { return W(i, a) > W(i, b) || (W(i, a) == W(i, b) && a < b); });
    double sum = 0.0;
    for (int k = 0; k < kMaxInfluences; ++k) sum += std::max(0.0, W(i, order[k]));
    if (sum <= 0.0) throw InputError("skinning weights of vertex " + std::to_string(i) + " are all zero");
    for (int k = 0; k < kMaxInfluences; ++k) {
      out.joint(i, k) = order[k];
      out.weight(i, k) = std::max(0.0, W(i, order[k])) / sum;
    }
  }
  return out;
}

}  // namespace gp
