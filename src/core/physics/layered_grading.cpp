#include "garment_prediction/core/physics/layered_grading.h"

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "garment_prediction/core/mesh/vertex_smoothing.h"
#include "garment_prediction/core/physics/self_contact.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw InputError(std::string("gradeWithoutCrossing: ") + what);
}

/// gap = n . sum_k w_k x_k over four vertices (a vertex minus its triangle's closest point, or one edge's closest
/// point minus the other's), kept at least `keep`.
struct LayerPair {
  std::array<int, 4> v;
  std::array<double, 4> w;
  Eigen::Vector3d n;
  double keep;
};

double gapOf(const LayerPair& p, const MatrixX3dR& X) {
  double s = 0.0;
  for (int k = 0; k < 4; ++k) s += p.w[k] * p.n.dot(X.row(p.v[k]).transpose());
  return s;
}

/// The pairs near at X, their directions and the gaps they keep taken there.
std::vector<LayerPair> nearPairs(SelfContactFinder& finder, const MatrixX3dR& X, const MatrixX3dR& from,
                                 const MatrixX3iR& F, double radius_m, double thickness_m) {
  std::vector<LayerPair> pairs;
  auto add = [&](LayerPair p) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) d += p.w[k] * X.row(p.v[k]).transpose();
    if (d.norm() < 1e-9) return;
    p.n = d.normalized();
    p.keep = std::clamp(gapOf(p, from), 0.0, thickness_m);
    pairs.push_back(p);
  };
  finder.find(X, radius_m, radius_m, 1);
  for (const PointTriangleContact& c : finder.pointTriangle()) {
    add({{c.vertex, F(c.face, 0), F(c.face, 1), F(c.face, 2)},
         {1.0, -c.barycentric[0], -c.barycentric[1], -c.barycentric[2]}, Eigen::Vector3d::Zero(), 0.0});
  }
  for (const EdgeEdgeContact& c : finder.edgeEdge()) {
    if (c.s <= 0.0 || c.s >= 1.0 || c.t <= 0.0 || c.t >= 1.0) continue;  // an end: its vertex-triangle pairs hold it
    const auto [a0, a1] = finder.edges()[c.edge_a];
    const auto [b0, b1] = finder.edges()[c.edge_b];
    add({{a0, a1, b0, b1}, {1.0 - c.s, c.s, -(1.0 - c.t), -c.t}, Eigen::Vector3d::Zero(), 0.0});
  }
  return pairs;
}

}  // namespace

MatrixX3dR gradeWithoutCrossing(const MatrixX3dR& from, const MatrixX3dR& to, const MatrixX3iR& F,
                                const LayeredGradingConfig& config) {
  require(from.rows() == to.rows(), "the two placements have different vertex counts");
  require(from.allFinite() && to.allFinite(), "a position is not finite");
  require(config.steps > 0 && config.iterations > 0 && config.thickness_m > 0.0 && config.smoothing_iterations >= 0,
          "steps and iterations must be positive, the thickness > 0, the smoothing not negative");
  const MatrixX3dR D = smoothedOverEdges(to - from, F, config.smoothing_iterations);
  const double step_m = D.rowwise().norm().maxCoeff() / config.steps;
  if (step_m == 0.0) return to;
  // Two layers close by at most two steps' moves in one step: pairs further than that cannot meet within it.
  const double radius_m = config.thickness_m + 2.0 * step_m;
  SelfContactFinder finder(F, static_cast<int>(from.rows()));
  MatrixX3dR X = from;
  for (int s = 1; s <= config.steps; ++s) {
    const std::vector<LayerPair> pairs = nearPairs(finder, X, from, F, radius_m, config.thickness_m);
    MatrixX3dR P = from + (static_cast<double>(s) / config.steps) * D;
    for (int it = 0; it < config.iterations; ++it) {
      for (const LayerPair& p : pairs) {
        const double depth = p.keep - gapOf(p, P);
        if (depth <= 0.0) continue;
        double w2 = 0.0;
        for (int k = 0; k < 4; ++k) w2 += p.w[k] * p.w[k];
        for (int k = 0; k < 4; ++k) P.row(p.v[k]) += (p.w[k] * depth / w2) * p.n.transpose();
      }
    }
    X = P;
  }
  return X;
}

}  // namespace gp
