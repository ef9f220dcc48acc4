#pragma once
// The garment's spatio-temporal graph and its prioritized subgraphs (paper sec. 3.3, 3.5, eq. 13).
//
// Nodes: 0..N-1 the garment vertices, N..N+23 the 24 SMPL joints. Spatial edges are the mesh edges; skeleton edges
// join each joint to its parent; each garment vertex is linked to its 4 nearest joints at rest. Temporal edges join
// a node at frame t to itself at t+1: the network reads them as the node's previous-frame values in its features
// (gcn_features.h), so they add no entries to the tables here.
//
// The topology is static, so each vertex's subgraph is sampled once: the nodes of its neighbourhood ordered by
// priority, a joint at hop order T weighing beta^T and a garment vertex beta^T * alpha (alpha, beta <= 1), the p
// highest kept. Our reading where the paper is silent: the walk starts at the vertex itself (hop 0), follows mesh
// edges, vertex-to-joint links and skeleton edges, but never from a joint back into the garment (every vertex near
// the root joint would otherwise be two hops from every other); equal priorities go to the node nearer at rest,
// then to the lower index, so the table is deterministic. Weights are the kept priorities normalized to sum 1.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct GarmentGraph {
  int num_vertices = 0;                        ///< N garment vertices; nodes N.. are the joints
  std::vector<std::vector<int>> mesh_edges;    ///< N lists of neighbouring vertices
  std::vector<std::array<int, 4>> vertex_joints;  ///< per vertex: its 4 nearest joints at rest (joint indices 0..23)
  std::vector<std::vector<int>> skeleton_edges;   ///< 24 lists of adjacent joints (parent and children)
  MatrixX3dR node_rest_m;                      ///< (N + 24) x 3 rest positions [m]: garment vertices, then joints
  int numNodes() const { return num_vertices + kNumJoints; }
};

/// Builds the graph from the garment in the body's rest pose (#V x 3 [m]), the rest joints (24 x 3 [m]) and the
/// kinematic tree. Throws InputError on an invalid mesh or a parent index out of range.
GarmentGraph buildGarmentGraph(const TriangleMesh& garment_rest, const Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>& J_rest,
                               const std::array<int, kNumJoints>& parents);

struct SamplerConfig {
  int size_p = 145;    ///< nodes per subgraph (paper: 145), >= 1
  double alpha = 0.9;  ///< garment-vertex decay against joints, (0, 1]
  double beta = 0.8;   ///< decay per hop, (0, 1]
  int max_hops = 32;   ///< the walk stops here even if fewer than p nodes were found (then rows are padded)
};

/// A fixed-width neighbour table: row i lists the p nodes of vertex i's subgraph, highest priority first.
/// Rows of a vertex whose neighbourhood has fewer than p nodes are padded with the vertex itself at weight 0.
struct SubgraphTable {
  int rows = 0;
  int width = 0;                 ///< p
  std::vector<int32_t> node;     ///< rows x width node indices (joints are N + j)
  std::vector<float> weight;     ///< rows x width, each row sums to 1
  std::vector<uint8_t> hop;      ///< rows x width hop orders (255 for padding); from sampling only, not stored in
                                 ///< model files (empty after loadGcnModel)
  SamplerConfig config;
};

/// Samples every vertex's subgraph. Throws InputError on a bad config.
SubgraphTable sampleSubgraphs(const GarmentGraph& graph, const SamplerConfig& config = SamplerConfig());

/// Throws InputError naming the row unless every index is below `num_nodes`, every weight finite and >= 0, and every
/// row's weights sum to 1 within 1e-4. `what` names the table in the message.
void validateSubgraphTable(const SubgraphTable& table, int num_nodes, const std::string& what);

}  // namespace gp
