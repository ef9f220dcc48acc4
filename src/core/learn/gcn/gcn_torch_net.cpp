#include "gcn_torch_net.h"

#include "garment_prediction/core/learn/gcn/subgraph_aggregation.h"

namespace gp {

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

struct SubgraphAggregate : public torch::autograd::Function<SubgraphAggregate> {
  static torch::Tensor forward(AutogradContext* ctx, torch::Tensor code, torch::Tensor node, torch::Tensor weight) {
    code = code.contiguous();
    const int64_t rows = node.size(0), p = node.size(1), C = code.size(1);
    torch::Tensor out = torch::empty({rows, C}, code.options());
    const float* c = code.data_ptr<float>();
    const int32_t* n = node.data_ptr<int32_t>();
    const float* w = weight.data_ptr<float>();
    float* o = out.data_ptr<float>();
    at::parallel_for(0, rows, 256, [&](int64_t b, int64_t e) {
      aggregateSubgraphs(c, static_cast<int>(C), n, w, static_cast<int>(p), static_cast<int>(b), static_cast<int>(e), o);
    });
    ctx->save_for_backward({node, weight});
    ctx->saved_data["code_rows"] = code.size(0);
    return out;
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor& node = saved[0];
    const torch::Tensor& weight = saved[1];
    const torch::Tensor g = grads[0].contiguous();
    const int64_t code_rows = ctx->saved_data["code_rows"].toInt(), C = g.size(1);
    torch::Tensor grad_code = torch::zeros({code_rows, C}, g.options());
    const float* gp_ = g.data_ptr<float>();
    const int32_t* n = node.data_ptr<int32_t>();
    const float* w = weight.data_ptr<float>();
    float* out = grad_code.data_ptr<float>();
    at::parallel_for(0, C, 1, [&](int64_t b, int64_t e) {
      aggregateSubgraphsTransposed(gp_, static_cast<int>(C), n, w, static_cast<int>(node.size(1)),
                                   static_cast<int>(node.size(0)), static_cast<int>(b), static_cast<int>(e), out);
    });
    return {grad_code, torch::Tensor(), torch::Tensor()};
  }
};

std::vector<std::pair<torch::nn::Linear*, DenseLayer*>> layerPairs(GcnNet& net, GcnModel& m) {
  std::vector<std::pair<torch::nn::Linear*, DenseLayer*>> pairs = {
      {&net->ge0, &m.garment_encoder[0]}, {&net->ge1, &m.garment_encoder[1]}, {&net->je0, &m.joint_encoder[0]},
      {&net->je1, &m.joint_encoder[1]},   {&net->d0, &m.decoder[0]},         {&net->d1, &m.decoder[1]},
      {&net->d2, &m.decoder[2]}};
  if (m.config.pose_code > 0) {
    pairs.push_back({&net->pe0, &m.pose_encoder[0]});
    pairs.push_back({&net->pe1, &m.pose_encoder[1]});
  }
  return pairs;
}

}  // namespace

torch::Tensor subgraphAggregate(const torch::Tensor& code, const torch::Tensor& node, const torch::Tensor& weight) {
  return SubgraphAggregate::apply(code, node, weight);
}

void loadWeights(GcnNet& net, const GcnModel& model) {
  torch::NoGradGuard no_grad;
  for (auto& [lin, dense] : layerPairs(net, const_cast<GcnModel&>(model))) {
    (*lin)->weight.copy_(torch::from_blob(dense->W.data(), {dense->W.rows(), dense->W.cols()}));
    (*lin)->bias.copy_(torch::from_blob(dense->b.data(), {dense->b.size()}));
  }
  if (net->embedding.defined()) {
    const MatrixXfR& E = model.vertex_embedding;
    net->embedding.copy_(torch::from_blob(const_cast<float*>(E.data()), {E.rows(), E.cols()}));
  }
}

void storeWeights(GcnNet& net, GcnModel& model) {
  for (auto& [lin, dense] : layerPairs(net, model)) {
    const torch::Tensor W = (*lin)->weight.detach().contiguous(), b = (*lin)->bias.detach().contiguous();
    dense->W = Eigen::Map<const MatrixXfR>(W.data_ptr<float>(), W.size(0), W.size(1));
    dense->b = Eigen::Map<const Eigen::VectorXf>(b.data_ptr<float>(), b.size(0));
  }
  if (net->embedding.defined()) {
    const torch::Tensor E = net->embedding.detach().contiguous();
    model.vertex_embedding = Eigen::Map<const MatrixXfR>(E.data_ptr<float>(), E.size(0), E.size(1));
  }
}

}  // namespace gp
