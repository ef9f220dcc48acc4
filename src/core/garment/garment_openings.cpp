#include "garment_prediction/core/garment/garment_openings.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <string>

#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {

/// Where p projects onto the segment a-b, its parameter kept within [lo, hi] (in units of the segment): its arc
/// length from a, and its distance.
std::pair<double, double> onSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    double lo = 0.0, double hi = 1.0) {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  const double s = length > 0.0 ? std::clamp((p - a).dot(d) / (length * length), lo, hi) : 0.0;
  return {s * length, (p - (a + s * d)).norm()};
}

/// p's arc length along the chain's two bones from its first joint, on the bone nearer p; each bone extended past
/// the chain's ends, so an opening that slides off them still reads how far.
double arcAlong(const Eigen::Vector3d& p, const std::array<int, 3>& chain, const Skeleton& skeleton) {
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d a = skeleton.jointPosition(chain[0]), b = skeleton.jointPosition(chain[1]),
                        c = skeleton.jointPosition(chain[2]);
  const auto [s1, d1] = onSegment(p, a, b, -kUnbounded, 1.0);
  const auto [s2, d2] = onSegment(p, b, c, 0.0, kUnbounded);
  return d1 < d2 ? s1 : (b - a).norm() + s2;
}

Eigen::Vector3d centre(const std::vector<int>& vertices, const MatrixX3dR& X) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const int v : vertices) sum += X.row(v).transpose();
  return sum / static_cast<double>(vertices.size());
}

int root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

}  // namespace

std::vector<GarmentOpening> findGarmentOpenings(const MatrixX3dR& V, const MatrixX3iR& F, const Skeleton& rest) {
  const int n = static_cast<int>(V.rows());
  if (F.size() > 0 && (F.minCoeff() < 0 || F.maxCoeff() >= n)) {
    throw InputError("garment openings: a face's vertex index is outside 0.." + std::to_string(n - 1));
  }
  std::map<std::pair<int, int>, int> faces_of_edge;
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      ++faces_of_edge[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<char> on_border(n, 0);
  for (const auto& [edge, count] : faces_of_edge) {
    if (count != 1) continue;
    on_border[edge.first] = on_border[edge.second] = 1;
    parent[root(parent, edge.first)] = root(parent, edge.second);
  }
  std::map<int, GarmentOpening> by_root;
  for (int v = 0; v < n; ++v) {
    if (on_border[v]) by_root[root(parent, v)].vertices.push_back(v);
  }
  std::vector<GarmentOpening> openings;
  for (auto& [r, opening] : by_root) {
    const Eigen::Vector3d c = centre(opening.vertices, V);
    double nearest = std::numeric_limits<double>::infinity();
    // The bones that give their joints a direction (a limb's, the spine's), not the pelvis's or collars' offsets.
    for (int j = 1; j < kNumJoints; ++j) {
      const int child = kSmplBoneChild[j];
      if (child < 0) continue;
      const double d = onSegment(c, rest.jointPosition(j), rest.jointPosition(child)).second;
      if (d < nearest) {
        nearest = d;
        opening.chain = {kSmplParents[j], j, child};
      }
    }
    opening.rest_arc_m = arcAlong(c, opening.chain, rest);
    openings.push_back(std::move(opening));
  }
  std::sort(openings.begin(), openings.end(),
            [](const GarmentOpening& a, const GarmentOpening& b) { return a.vertices.front() < b.vertices.front(); });
  return openings;
}

double openingRiseM(const GarmentOpening& opening, const MatrixX3dR& X, const Skeleton& posed) {
  for (const int v : opening.vertices) {
    if (v >= X.rows()) throw InputError("garment openings: " + std::to_string(X.rows()) + " positions for the garment");
  }
  return opening.rest_arc_m - arcAlong(centre(opening.vertices, X), opening.chain, posed);
}

}  // namespace gp
