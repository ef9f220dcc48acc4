#include "garment_prediction/core/physics/cloth_quality.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/self_intersection.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

ClothQualityMeter::ClothQualityMeter(const TriangleMesh& rest)
    : F_(rest.F), num_vertices_(static_cast<int>(rest.V.rows())) {
  validateMesh(rest, "cloth rest mesh");
  const MeshTopology topology = buildTopology(rest.F, static_cast<int>(rest.V.rows()));
  for (int e = 0; e < topology.numEdges(); ++e) {
    const int a = topology.edges(e, 0), b = topology.edges(e, 1);
    const double len = (rest.V.row(a) - rest.V.row(b)).norm();
    if (!(len > 0)) throw InputError("cloth rest mesh: edge " + std::to_string(a) + "-" + std::to_string(b) + " has zero length");
    edges_.push_back({a, b});
    rest_m_.push_back(len);
  }
  strain_.resize(rest_m_.size());
}

ClothQuality ClothQualityMeter::measure(const MatrixX3dR& X, bool self_intersections) const {
  if (X.rows() != num_vertices_) {
    throw InputError("cloth quality: " + std::to_string(X.rows()) + " positions for a mesh of " +
                     std::to_string(num_vertices_) + " vertices");
  }
  ClothQuality q;
  for (size_t e = 0; e < edges_.size(); ++e) {
    const double ratio = (X.row(edges_[e][0]) - X.row(edges_[e][1])).norm() / rest_m_[e];
    strain_[e] = std::abs(ratio - 1.0);
    q.edges_over_1_5 += ratio > 1.5 ? 1 : 0;
    q.edges_over_2 += ratio > 2.0 ? 1 : 0;
  }
  if (!strain_.empty()) {
    const size_t k = std::min(strain_.size() - 1, static_cast<size_t>(std::ceil(0.99 * strain_.size())) - 1);
    std::nth_element(strain_.begin(), strain_.begin() + k, strain_.end());
    q.p99_strain = strain_[k];
    q.max_strain = *std::max_element(strain_.begin() + k, strain_.end());
  }
  if (self_intersections) q.self_intersections = countSelfIntersections(X, F_);
  return q;
}

}  // namespace gp
