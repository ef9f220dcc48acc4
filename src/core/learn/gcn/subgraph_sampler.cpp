#include "garment_prediction/core/learn/gcn/subgraph_sampler.h"

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/util/error.h"

namespace gp {

GarmentGraph buildGarmentGraph(const TriangleMesh& garment_rest,
                               const Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>& J_rest,
                               const std::array<int, kNumJoints>& parents) {
  validateMesh(garment_rest, "garment");
  GarmentGraph g;
  const int n = static_cast<int>(garment_rest.V.rows());
  g.num_vertices = n;
  g.mesh_edges.assign(n, {});
  for (int f = 0; f < garment_rest.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = garment_rest.F(f, k), b = garment_rest.F(f, (k + 1) % 3);
      g.mesh_edges[a].push_back(b);
      g.mesh_edges[b].push_back(a);
    }
  }
  for (auto& e : g.mesh_edges) {
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
  }
  g.skeleton_edges.assign(kNumJoints, {});
  for (int j = 1; j < kNumJoints; ++j) {
    const int p = parents[j];
    if (p < 0 || p >= kNumJoints) throw InputError("joint " + std::to_string(j) + " has parent " + std::to_string(p));
    g.skeleton_edges[j].push_back(p);
    g.skeleton_edges[p].push_back(j);
  }
  g.vertex_joints.resize(n);
  for (int i = 0; i < n; ++i) {
    std::array<std::pair<double, int>, kNumJoints> d;
    for (int j = 0; j < kNumJoints; ++j) d[j] = {(J_rest.row(j) - garment_rest.V.row(i)).squaredNorm(), j};
    std::partial_sort(d.begin(), d.begin() + 4, d.end());
    for (int k = 0; k < 4; ++k) g.vertex_joints[i][k] = d[k].second;
  }
  g.node_rest_m.resize(n + kNumJoints, 3);
  g.node_rest_m.topRows(n) = garment_rest.V;
  g.node_rest_m.bottomRows(kNumJoints) = J_rest;
  return g;
}

SubgraphTable sampleSubgraphs(const GarmentGraph& graph, const SamplerConfig& config) {
  if (config.size_p < 1) throw InputError("subgraph size p must be at least 1");
  if (!(config.alpha > 0 && config.alpha <= 1) || !(config.beta > 0 && config.beta <= 1)) {
    throw InputError("subgraph decays alpha and beta must be in (0, 1]");
  }
  if (config.max_hops < 1 || config.max_hops > 254) throw InputError("max_hops must be in [1, 254]");
  const int n = graph.num_vertices, p = config.size_p;
  SubgraphTable t;
  t.rows = n;
  t.width = p;
  t.config = config;
  t.node.assign(static_cast<size_t>(n) * p, 0);
  t.weight.assign(static_cast<size_t>(n) * p, 0.0f);
  t.hop.assign(static_cast<size_t>(n) * p, 255);

  struct Candidate {
    double priority, distance;
    int node, hop;
  };
  std::vector<int> seen_at(graph.numNodes(), -1);  // last root that reached the node: no clearing per root
  std::vector<Candidate> found;
  std::vector<int> frontier, next;
  for (int root = 0; root < n; ++root) {
    found.clear();
    frontier = {root};
    seen_at[root] = root;
    auto priority = [&](int node, int hop) {
      return std::pow(config.beta, hop) * (node < n ? config.alpha : 1.0);
    };
    auto add = [&](int node, int hop) {
      if (seen_at[node] == root) return;
      seen_at[node] = root;
      next.push_back(node);
      found.push_back({priority(node, hop), (graph.node_rest_m.row(node) - graph.node_rest_m.row(root)).norm(), node, hop});
    };
    found.push_back({priority(root, 0), 0.0, root, 0});
    // Breadth-first by hop order, until no node of a later hop can outrank the p best found.
    for (int hop = 1; hop <= config.max_hops && !frontier.empty(); ++hop) {
      next.clear();
      for (int u : frontier) {
        if (u < n) {
          for (int v : graph.mesh_edges[u]) add(v, hop);
          for (int j : graph.vertex_joints[u]) add(n + j, hop);
        } else {
          for (int j : graph.skeleton_edges[u - n]) add(n + j, hop);
        }
      }
      frontier.swap(next);
      if (static_cast<int>(found.size()) >= p) {
        // Everything at the next hop weighs at most beta^(hop+1); keep walking only while that can still enter.
        std::nth_element(found.begin(), found.begin() + (p - 1), found.end(), [](const Candidate& a, const Candidate& b) {
          return a.priority > b.priority;
        });
        double pth = 1.0;
        for (int k = 0; k < p; ++k) pth = std::min(pth, found[k].priority);
        if (std::pow(config.beta, hop + 1) < pth) break;
      }
    }
    std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
      if (a.priority != b.priority) return a.priority > b.priority;
      if (a.distance != b.distance) return a.distance < b.distance;
      return a.node < b.node;
    });
    const int kept = std::min<int>(p, static_cast<int>(found.size()));
    double total = 0.0;
    for (int k = 0; k < kept; ++k) total += found[k].priority;
    for (int k = 0; k < p; ++k) {
      const size_t at = static_cast<size_t>(root) * p + k;
      if (k < kept) {
        t.node[at] = found[k].node;
        t.weight[at] = static_cast<float>(found[k].priority / total);
        t.hop[at] = static_cast<uint8_t>(found[k].hop);
      } else {
        t.node[at] = root;
      }
    }
  }
  return t;
}

void validateSubgraphTable(const SubgraphTable& table, int num_nodes, const std::string& what) {
  const size_t cells = static_cast<size_t>(table.rows) * table.width;
  if (table.rows < 0 || table.width < 1 || table.node.size() != cells || table.weight.size() != cells) {
    throw InputError(what + ": table of " + std::to_string(table.rows) + " x " + std::to_string(table.width) +
                     " holds " + std::to_string(table.node.size()) + " nodes and " +
                     std::to_string(table.weight.size()) + " weights");
  }
  for (int r = 0; r < table.rows; ++r) {
    double sum = 0.0;
    for (int k = 0; k < table.width; ++k) {
      const size_t at = static_cast<size_t>(r) * table.width + k;
      if (table.node[at] < 0 || table.node[at] >= num_nodes) {
        throw InputError(what + ": row " + std::to_string(r) + " names node " + std::to_string(table.node[at]) +
                         " of " + std::to_string(num_nodes));
      }
      if (!std::isfinite(table.weight[at]) || table.weight[at] < 0) {
        throw InputError(what + ": row " + std::to_string(r) + " has a negative or non-finite weight");
      }
      sum += table.weight[at];
    }
    if (std::abs(sum - 1.0) > 1e-4) {
      throw InputError(what + ": row " + std::to_string(r) + " weights sum to " + std::to_string(sum));
    }
  }
}

}  // namespace gp
