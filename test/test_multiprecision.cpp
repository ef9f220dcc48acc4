// The multi-precision mesh: deformation degree and thresholds, adaptive Loop refinement, region-restricted QEM,
// division and the sequence carried onto it.

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "garment_prediction/core/multiprecision/adaptive_loop.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/mesh/curvature.h"
#include "garment_prediction/core/multiprecision/deformation_degree.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/multiprecision/multiprecision_mesh.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"
#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"
#include "garment_prediction/core/multiprecision/region_coarsening.h"
#include "mesh_fixtures.h"
#include "test_util.h"

namespace {

using gp::MatrixX3dR;
using gp::TriangleMesh;
using gp_test::icosphere;
using gp_test::unitGrid;

TEST(DeformationDegree, SamplesThresholdsAndLabels) {
  EXPECT_EQ(gp::sampledFrames(100, {4, 0, 20}), (std::vector<int>{20, 40, 60, 80}));
  EXPECT_EQ(gp::sampledFrames(100, {3, 10, 5}), (std::vector<int>{5, 15, 25}));
  EXPECT_THROW(gp::sampledFrames(100, {5, 30, 0}), gp::InputError);  // needs 121 frames
  EXPECT_THROW(gp::sampledFrames(100, {0, 1, 0}), gp::InputError);
  EXPECT_THROW(gp::sampledFrames(100, {2, 1, 100}), gp::InputError);

  Eigen::VectorXd degree(10);
  degree << 0.5, 0.1, 0.9, 0.3, 0.7, 0.2, 0.8, 0.4, 0.6, 0.0;
  const gp::RegionThresholds t = gp::thresholdsFromFractions(degree, 0.3, 0.2);
  const std::vector<gp::Region> labels = gp::classifyVertices(degree, t);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), gp::Region::kLow), 3);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), gp::Region::kHigh), 2);
  EXPECT_EQ(labels[2], gp::Region::kHigh);
  EXPECT_EQ(labels[9], gp::Region::kLow);
  EXPECT_THROW(gp::thresholdsFromFractions(degree, 0.7, 0.5), gp::InputError);
  EXPECT_THROW(gp::classifyVertices(degree, {0.5, 0.4}), gp::InputError);
  EXPECT_THROW(gp::classifyVertices(degree, {NAN, 0.4}), gp::InputError);

  // A sheet that folds in its middle third: the fold is the most deformed; frames of another size are rejected.
  const TriangleMesh grid = unitGrid(30);
  const gp::MeshTopology topo = gp::buildTopology(grid.F, grid.V.rows());
  std::vector<gp::MatrixX3fR> frames(6, grid.V.cast<float>());
  for (auto& frame : frames) {
    for (int i = 0; i < frame.rows(); ++i) {
      const double x = frame(i, 0);
      if (x > 1.0 / 3 && x < 2.0 / 3) frame(i, 2) = static_cast<float>(0.02 * std::sin(6 * M_PI * x) * std::sin(6 * M_PI * x));
    }
  }
  const Eigen::VectorXd F = gp::deformationDegree(frames, grid.F, topo, {3, 2, 0, 0});
  double fold = 0.0, flat = 0.0;
  for (int i = 0; i < grid.V.rows(); ++i) {
    const double x = grid.V(i, 0);
    if (x > 0.4 && x < 0.6) fold = std::max(fold, F[i]);
    if (x < 0.25 || x > 0.75) flat = std::max(flat, F[i]);
  }
  EXPECT_EQ(flat, 0.0);
  EXPECT_GT(fold, 1e-3);
  frames[2].conservativeResize(10, 3);
  EXPECT_THROW(gp::deformationDegree(frames, grid.F, topo, {3, 2, 0, 0}), gp::InputError);
}

/// Border edges of m as vertex-position pairs (midpoints), for "no new border appears inside".
std::vector<Eigen::Vector3d> borderMidpoints(const TriangleMesh& m) {
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  std::vector<Eigen::Vector3d> mid;
  for (int e = 0; e < t.numEdges(); ++e) {
    if (t.isBorderEdge(e)) mid.push_back(0.5 * (m.V.row(t.edges(e, 0)) + m.V.row(t.edges(e, 1))).transpose());
  }
  return mid;
}

/// True if p lies on the unit square's outline.
bool onUnitSquareOutline(const Eigen::Vector3d& p) {
  const double d = std::min({std::abs(p.x()), std::abs(p.x() - 1), std::abs(p.y()), std::abs(p.y() - 1)});
  return d < 1e-12;
}

TEST(AdaptiveLoop, RefinesAPatchWithoutCracks) {
  const TriangleMesh grid = unitGrid(20);
  const gp::MeshTopology t = gp::buildTopology(grid.F, grid.V.rows());
  std::vector<char> refine(grid.F.rows(), 0);
  for (int f = 0; f < grid.F.rows(); ++f) {
    const Eigen::Vector3d c = (grid.V.row(grid.F(f, 0)) + grid.V.row(grid.F(f, 1)) + grid.V.row(grid.F(f, 2))) / 3.0;
    refine[f] = c.x() < 0.4 && c.y() > 0.3 && c.y() < 0.7;  // touches the left border
  }
  const gp::RefinedMesh r = gp::refineLoopRedGreen(grid, t, refine);
  EXPECT_TRUE(gp::isManifoldOriented(r.mesh));
  EXPECT_GE(r.num_red, std::count(refine.begin(), refine.end(), 1));  // the request, plus the closure
  EXPECT_GT(r.num_green, 0);
  // 1-to-4 and 1-to-2 splits: faces = unchanged + 4 red + 2 green.
  EXPECT_EQ(r.mesh.F.rows(), grid.F.rows() + 3 * r.num_red + r.num_green);
  // The Euler characteristic of the disc (V - E + F = 1) survives: nothing torn, nothing glued.
  const gp::MeshTopology rt = gp::buildTopology(r.mesh.F, r.mesh.V.rows());
  EXPECT_EQ(r.mesh.V.rows() - rt.numEdges() + r.mesh.F.rows(), 1);
  // No border inside the mesh (a crack or a T-junction would make one), and the plane stays a plane.
  for (const Eigen::Vector3d& p : borderMidpoints(r.mesh)) EXPECT_TRUE(onUnitSquareOutline(p)) << p.transpose();
  EXPECT_LT(r.mesh.V.col(2).cwiseAbs().maxCoeff(), 1e-15);
  // Every original vertex is where it was.
  EXPECT_EQ((r.mesh.V.topRows(grid.V.rows()) - grid.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(gp::refineLoopRedGreen(grid, t, std::vector<char>(3, 1)), gp::InputError);
}

TEST(AdaptiveLoop, UniformRefinementOfAClosedMeshMatchesLoop) {
  const TriangleMesh ico = icosphere(1.0, 0);
  const gp::MeshTopology t = gp::buildTopology(ico.F, ico.V.rows());
  gp::LoopConfig smooth;
  smooth.smooth_original_vertices = true;
  const gp::RefinedMesh r = gp::refineLoopRedGreen(ico, t, std::vector<char>(ico.F.rows(), 1), smooth);
  EXPECT_EQ(r.mesh.F.rows(), 80);
  EXPECT_EQ(r.mesh.V.rows(), 12 + 30);
  EXPECT_EQ(r.num_green, 0);
  EXPECT_TRUE(gp::isManifoldOriented(r.mesh));
  // Loop's masks on the icosahedron (valence 5, |v| = 1, edge 1.0515 for the unit circumradius): by symmetry every
  // even vertex lands at radius 1 - 5 beta (1 - cos) and every odd one at the mask's combination of 4 corners.
  const double beta = (0.625 - std::pow(0.375 + 0.25 * std::cos(2 * M_PI / 5), 2)) / 5;
  const double neighbour_dot = 1.0 / std::sqrt(5.0);  // cosine between adjacent icosahedron vertices
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(r.mesh.V.row(i).norm(), 1 - 5 * beta * (1 - neighbour_dot), 1e-12);
  for (int i = 12; i < 42; ++i) EXPECT_NEAR(r.mesh.V.row(i).norm(), r.mesh.V.row(12).norm(), 1e-12);
}

/// An irregular closed mesh: a triangular bipyramid (equator valence 4, poles valence 3) with uneven positions.
TriangleMesh irregularBipyramid() {
  TriangleMesh m;
  m.V.resize(5, 3);
  m.V << 1.0, 0.1, 0.05,  // e0
      -0.4, 0.9, -0.1,    // e1
      -0.6, -0.7, 0.2,    // e2
      0.1, -0.05, 1.3,    // top
      -0.2, 0.15, -0.8;   // bottom
  m.F.resize(6, 3);
  m.F << 3, 0, 1, 3, 1, 2, 3, 2, 0, 4, 1, 0, 4, 2, 1, 4, 0, 2;
  return m;
}

/// Index of the row of V equal to p within 1e-12, or -1.
int findVertex(const MatrixX3dR& V, const Eigen::RowVector3d& p) {
  for (int i = 0; i < V.rows(); ++i) {
    if ((V.row(i) - p).cwiseAbs().maxCoeff() < 1e-12) return i;
  }
  return -1;
}

TEST(AdaptiveLoop, MasksByValueOnAnIrregularMesh) {
  const TriangleMesh m = irregularBipyramid();
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  ASSERT_TRUE(gp::isManifoldOriented(m));
  gp::LoopConfig smooth;
  smooth.smooth_original_vertices = true;
  const gp::RefinedMesh r = gp::refineLoopRedGreen(m, t, std::vector<char>(6, 1), smooth);
  ASSERT_EQ(r.mesh.V.rows(), 5 + 9);
  // Every edge (a, b) with opposite corners c, d has its new vertex at 3/8 (a + b) + 1/8 (c + d), written out here
  // from the faces rather than from the topology the code uses. A midpoint rule misses all nine.
  const int edges[9][4] = {{3, 0, 1, 2}, {3, 1, 2, 0}, {3, 2, 0, 1}, {4, 0, 2, 1}, {4, 1, 0, 2},
                           {4, 2, 1, 0}, {0, 1, 3, 4}, {1, 2, 3, 4}, {2, 0, 3, 4}};
  for (const auto& e : edges) {
    const Eigen::RowVector3d expected = 0.375 * (m.V.row(e[0]) + m.V.row(e[1])) + 0.125 * (m.V.row(e[2]) + m.V.row(e[3]));
    EXPECT_GE(findVertex(r.mesh.V.bottomRows(9), expected), 0) << "edge " << e[0] << "-" << e[1];
  }
  // Loop's vertex mask (1 - n beta) v + beta * (sum of the n neighbours): beta = 3/16 at valence 3 (the poles),
  // 31/256 at valence 4 (the equator).
  const Eigen::RowVector3d equator_sum = m.V.row(0) + m.V.row(1) + m.V.row(2);
  const Eigen::RowVector3d top = (1 - 3 * 3.0 / 16) * m.V.row(3) + 3.0 / 16 * equator_sum;
  EXPECT_LT((r.mesh.V.row(3) - top).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::RowVector3d e0 =
      (1 - 4 * 31.0 / 256) * m.V.row(0) + 31.0 / 256 * (m.V.row(1) + m.V.row(2) + m.V.row(3) + m.V.row(4));
  EXPECT_LT((r.mesh.V.row(0) - e0).cwiseAbs().maxCoeff(), 1e-12);
  // Without the option the original vertices stay; the edge mask is the same.
  const gp::RefinedMesh fixed = gp::refineLoopRedGreen(m, t, std::vector<char>(6, 1));
  EXPECT_EQ((fixed.mesh.V.topRows(5) - m.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((fixed.mesh.V.bottomRows(9) - r.mesh.V.bottomRows(9)).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(AdaptiveLoop, BorderEdgesTakeTheMidpointAndInteriorEdgesTheMaskOnAnOpenPatch) {
  // Two triangles (0, 1, 2) and (0, 2, 3) of an uneven quad, both refined: the shared diagonal 0-2 gets
  // 3/8 (v0 + v2) + 1/8 (v1 + v3), the four border edges their midpoints.
  TriangleMesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1.2, 0.1, 0.3, 0.9, 1.1, -0.2, -0.1, 0.8, 0.1;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 2, 3;
  const gp::RefinedMesh r = gp::refineLoopRedGreen(m, gp::buildTopology(m.F, 4), {1, 1});
  ASSERT_EQ(r.mesh.V.rows(), 4 + 5);
  EXPECT_GE(findVertex(r.mesh.V, 0.375 * (m.V.row(0) + m.V.row(2)) + 0.125 * (m.V.row(1) + m.V.row(3))), 4);
  for (const auto& e : {std::pair<int, int>{0, 1}, {1, 2}, {2, 3}, {3, 0}}) {
    EXPECT_GE(findVertex(r.mesh.V, 0.5 * (m.V.row(e.first) + m.V.row(e.second))), 4) << e.first << "-" << e.second;
  }
}

TEST(RegionCoarsening, KeepsTheRateTheOutlineAndTheRest) {
  const TriangleMesh grid = unitGrid(50);
  std::vector<char> region(grid.F.rows(), 0);
  int region_vertices = 0;
  std::vector<char> in(grid.V.rows(), 0);
  for (int f = 0; f < grid.F.rows(); ++f) {
    bool all = true;
    for (int k = 0; k < 3; ++k) all = all && grid.V(grid.F(f, k), 0) <= 0.6 + 1e-12;
    region[f] = all;
    if (all) in[grid.F(f, 0)] = in[grid.F(f, 1)] = in[grid.F(f, 2)] = 1;
  }
  for (const char c : in) region_vertices += c;
  const int remove = region_vertices - static_cast<int>(0.2 * region_vertices);
  const gp::CoarsenedMesh c = gp::coarsenRegion(grid, region, remove);
  EXPECT_TRUE(gp::isManifoldOriented(c.mesh));
  EXPECT_EQ(c.mesh.V.rows(), grid.V.rows() - c.removed_vertices);
  // The region's interior can lose all but its outline: the rate is met within 2 % of the region.
  EXPECT_GT(c.removed_vertices, remove - region_vertices / 50);
  EXPECT_LE(c.removed_vertices, remove);
  EXPECT_LT(c.mesh.V.col(2).cwiseAbs().maxCoeff(), 1e-12);  // a flat region stays flat
  // Vertices outside the region and on its outline are untouched and keep their index; borders stay borders.
  std::set<int> kept;
  for (int i = 0; i < c.mesh.V.rows(); ++i) {
    if (c.source_vertex[i] >= 0) {
      kept.insert(c.source_vertex[i]);
      EXPECT_EQ((c.mesh.V.row(i) - grid.V.row(c.source_vertex[i])).norm(), 0.0);
    }
  }
  for (int i = 0; i < grid.V.rows(); ++i) {
    if (grid.V(i, 0) >= 0.6 - 1e-12 || onUnitSquareOutline(grid.V.row(i).transpose())) {
      EXPECT_TRUE(kept.count(i)) << "vertex " << i << " at " << grid.V.row(i);
    }
  }
  for (const Eigen::Vector3d& p : borderMidpoints(c.mesh)) EXPECT_TRUE(onUnitSquareOutline(p)) << p.transpose();
  EXPECT_NEAR(gp::surfaceArea(c.mesh), 1.0, 1e-9);
  EXPECT_GE(gp::minCornerAngle(c.mesh), 10.0 * M_PI / 180.0 - 1e-12);
}

/// The unit sheet with a fold along x = 0.5 (a ridge 3 cm high, 10 cm wide) and labels from its deformation degree.
struct FoldedSheet {
  TriangleMesh rest;
  std::vector<gp::MatrixX3fR> frames;
  std::vector<gp::Region> labels;
};

FoldedSheet foldedSheet(int n) {
  FoldedSheet s;
  s.rest = unitGrid(n);
  for (int t = 0; t < 4; ++t) {
    gp::MatrixX3fR frame = s.rest.V.cast<float>();
    for (int i = 0; i < frame.rows(); ++i) {
      const double x = s.rest.V(i, 0) - 0.5;
      frame(i, 2) = static_cast<float>((0.02 + 0.005 * t) * std::exp(-x * x / (2 * 0.03 * 0.03)));
    }
    s.frames.push_back(frame);
  }
  const gp::MeshTopology topo = gp::buildTopology(s.rest.F, s.rest.V.rows());
  const Eigen::VectorXd degree = gp::deformationDegree(s.frames, s.rest.F, topo, {4, 1, 0, 1});
  s.labels = gp::classifyVertices(degree, gp::thresholdsFromFractions(degree, 0.6, 0.15));
  return s;
}

TEST(MultiPrecisionMesh, DividesAFoldedSheet) {
  const FoldedSheet s = foldedSheet(40);
  const gp::MultiPrecisionMesh mp = gp::divideMesh(s.rest, s.labels);
  EXPECT_TRUE(gp::isManifoldOriented(mp.mesh));
  EXPECT_GT(mp.refined_faces, 0);
  EXPECT_GT(mp.removed_vertices, 0);
  for (const Eigen::Vector3d& p : borderMidpoints(mp.mesh)) EXPECT_TRUE(onUnitSquareOutline(p)) << p.transpose();
  EXPECT_NEAR(gp::surfaceArea(mp.mesh), 1.0, 1e-9);  // flat at rest: refined and coarsened parts still tile it
  ASSERT_EQ(static_cast<int>(mp.labels.size()), mp.mesh.V.rows());
  gp::validateTransfer(mp.mp_from_original, mp.mesh.V.rows(), "mp_from_original");
  gp::validateTransfer(mp.original_from_mp, s.rest.V.rows(), "original_from_mp");
  // High vertices sit on the fold, low ones away from it.
  for (int i = 0; i < mp.mesh.V.rows(); ++i) {
    const double x = std::abs(mp.mesh.V(i, 0) - 0.5);
    if (mp.labels[i] == gp::Region::kHigh) EXPECT_LT(x, 0.2) << i;
    if (mp.labels[i] == gp::Region::kLow) EXPECT_GT(x, 0.05) << i;
  }
  // The vertex count obeys the rate: the low region keeps about 20 % (its outline and the borders stay).
  const int n_low = static_cast<int>(std::count(s.labels.begin(), s.labels.end(), gp::Region::kLow));
  const int low_after = static_cast<int>(std::count(mp.labels.begin(), mp.labels.end(), gp::Region::kLow));
  EXPECT_LT(low_after, 0.2 * n_low + 4 * 40);
  EXPECT_GT(low_after, 0.2 * n_low - 10);
  // Round trip: exact where the mesh was kept or refined; on the fold frames, the coarse part is flat, so exact too.
  for (const auto& frame : s.frames) {
    const Eigen::VectorXd err = gp::roundTripError(mp, frame);
    EXPECT_LT(err.maxCoeff(), 2e-4);
  }
}

TEST(MultiPrecisionMesh, SequenceTransfersToTheDividedMeshAndBack) {
  // A long-sleeve shirt with labels from its own rest curvature, and a frame bent smoothly: the division's error
  // (vertices of the coarsened parts interpolated on the coarse faces) is small against the 1 cm edges.
  const TriangleMesh& shirt = gp_test::garment("long_sleeves");
  const gp::MeshTopology topo = gp::buildTopology(shirt.F, shirt.V.rows());
  const std::vector<gp::MatrixX3fR> frames(1, shirt.V.cast<float>());
  const Eigen::VectorXd degree = gp::deformationDegree(frames, shirt.F, topo, {1, 1, 0, 1});
  const std::vector<gp::Region> labels = gp::classifyVertices(degree, gp::thresholdsFromFractions(degree, 0.5, 0.2));
  const gp::MultiPrecisionMesh mp = gp::divideMesh(shirt, labels);
  EXPECT_TRUE(gp::isManifoldOriented(mp.mesh));
  // Every border of the result lies on the shirt's border (hems, cuffs, collar keep their shape).
  const gp::MeshTransfer on_shirt = gp::closestPointTransfer(shirt, [&] {
    const auto mid = borderMidpoints(mp.mesh);
    MatrixX3dR P(mid.size(), 3);
    for (size_t i = 0; i < mid.size(); ++i) P.row(i) = mid[i].transpose();
    return P;
  }());
  for (int r = 0; r < on_shirt.rows(); ++r) {
    for (int k = on_shirt.row_start[r]; k < on_shirt.row_start[r + 1]; ++k) {
      if (on_shirt.weight[k] > 1e-9) EXPECT_TRUE(topo.border_vertex[on_shirt.index[k]]) << "border edge " << r;
    }
  }
  // No slivers: the coarsening refuses corners under min_angle_deg (10), the green halves keep at least half an
  // angle; so the sharpest corner is at least the smaller of the two (10.4 degrees on the shirt of 22; without its
  // angle test the coarsening makes one of 0.5).
  const double floor_rad = std::min(gp::DivisionConfig{}.min_angle_deg * M_PI / 180.0,
                                    0.5 * gp::minCornerAngle(shirt));
  EXPECT_GE(gp::minCornerAngle(mp.mesh), floor_rad);
  const Eigen::VectorXd rest_err = gp::roundTripError(mp, shirt.V.cast<float>());
  gp::MatrixX3fR bent = shirt.V.cast<float>();
  for (int i = 0; i < bent.rows(); ++i) bent(i, 2) += static_cast<float>(0.05 * std::sin(4.0 * shirt.V(i, 1)));
  const Eigen::VectorXd bent_err = gp::roundTripError(mp, bent);
  EXPECT_LT(rest_err.mean(), 1e-3);  // [m]
  EXPECT_LT(rest_err.maxCoeff(), 8e-3);
  EXPECT_LT(bent_err.mean(), 1.5e-3);
  EXPECT_LT(bent_err.maxCoeff(), 1e-2);
  // Skinning weights transfer with the same rows: each multi-precision row is still a convex combination.
  Eigen::MatrixXd W = (Eigen::MatrixXd::Random(shirt.V.rows(), 24).array() + 1.0).matrix();
  W = W.array().colwise() / W.rowwise().sum().array();
  Eigen::MatrixXd W_mp;
  mp.mp_from_original.apply(W, W_mp);
  EXPECT_EQ(W_mp.rows(), mp.mesh.V.rows());
  EXPECT_GE(W_mp.minCoeff(), 0.0);
  EXPECT_LT((W_mp.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
  // Shares of the original carried by each multi-precision vertex (the GCN's loss weights): they add up to the
  // shirt's vertex count; a vertex of the coarsened parts carries more than one original vertex on average, one of
  // the refined parts less (a share of 1 everywhere, a count of rows per source, would tell them apart neither).
  const Eigen::VectorXd share = mp.original_from_mp.sourceShares();
  ASSERT_EQ(share.size(), mp.mesh.V.rows());
  EXPECT_NEAR(share.sum(), static_cast<double>(shirt.V.rows()), 1e-6);
  double low = 0, high = 0;
  int n_low = 0, n_high = 0;
  for (int i = 0; i < share.size(); ++i) {
    if (mp.labels[i] == gp::Region::kLow) low += share[i], ++n_low;
    if (mp.labels[i] == gp::Region::kHigh) high += share[i], ++n_high;
  }
  ASSERT_GT(n_low, 0);
  ASSERT_GT(n_high, 0);
  EXPECT_GT(low / n_low, 1.2);
  EXPECT_LT(high / n_high, 0.8);
}

TEST(MultiPrecisionMesh, RejectsBadInput) {
  const TriangleMesh grid = unitGrid(6);
  const std::vector<gp::Region> labels(grid.V.rows(), gp::Region::kMedium);
  EXPECT_THROW(gp::divideMesh(grid, std::vector<gp::Region>(5)), gp::InputError);
  gp::DivisionConfig bad;
  bad.coarsening_rate = 0.0;
  EXPECT_THROW(gp::divideMesh(grid, labels, bad), gp::InputError);
  TriangleMesh degenerate = grid;
  degenerate.V.row(7) = degenerate.V.row(8);
  try {
    gp::divideMesh(degenerate, labels);
    FAIL() << "accepted a degenerate face";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  TriangleMesh nonmanifold = grid;
  nonmanifold.F.conservativeResize(grid.F.rows() + 1, 3);
  nonmanifold.F.row(grid.F.rows()) << grid.F(0, 0), grid.F(0, 1), 20;  // a third face on face 0's first edge
  EXPECT_THROW(gp::divideMesh(nonmanifold, labels), gp::InputError);
  // All medium: nothing to do, the mesh comes back as it was with identity maps.
  const gp::MultiPrecisionMesh same = gp::divideMesh(grid, labels);
  EXPECT_EQ(same.mesh.V.rows(), grid.V.rows());
  EXPECT_EQ((same.mesh.V - grid.V).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(gp::roundTripError(same, grid.V.cast<float>()).maxCoeff(), 0.0);
}

/// A short sequence of the folded sheet (flat at rest, then folding), as gp simulate would write it.
gp::ClothSequence foldedSequence() {
  const FoldedSheet sheet = foldedSheet(30);
  gp::ClothSequence seq;
  seq.scene = "folded_sheet";
  seq.fps = 30;
  seq.rest = sheet.rest;
  seq.frames.push_back(sheet.rest.V.cast<float>());
  for (const auto& f : sheet.frames) seq.frames.push_back(f);
  return seq;
}

TEST(MultiPrecisionSequence, CarriesTheSequenceAndRoundTripsThroughItsFile) {
  const gp::ClothSequence seq = foldedSequence();
  gp::MultiPrecisionConfig config;
  config.sampling = {4, 1, 1, 1};
  config.low_fraction = 0.6;
  config.high_fraction = 0.15;
  gp::MultiPrecisionReport report;
  const gp::MultiPrecisionSequence mp = gp::makeMultiPrecision(seq, config, &report);
  EXPECT_EQ(report.low + report.medium + report.high, seq.rest.V.rows());
  EXPECT_NEAR(report.low, 0.6 * seq.rest.V.rows(), 1.0);
  ASSERT_EQ(mp.sequence.frames.size(), seq.frames.size());
  EXPECT_LT(report.max_error_m, 2e-4);
  // The transferred first frame is the multi-precision rest mesh.
  EXPECT_LT((mp.sequence.frames[0].cast<double>() - mp.sequence.rest.V).cwiseAbs().maxCoeff(), 1e-6);
  // Explicit thresholds give the same division as the fractions that produced them.
  gp::MultiPrecisionConfig given = config;
  given.thresholds = mp.thresholds;
  const gp::MultiPrecisionSequence same = gp::makeMultiPrecision(seq, given);
  EXPECT_EQ(same.labels, mp.labels);

  const std::string path = gp_test::tmpPath("mp.h5");
  gp::saveMultiPrecision(mp, path);
  const gp::MultiPrecisionSequence r = gp::loadMultiPrecision(path);
  EXPECT_EQ(r.labels, mp.labels);
  EXPECT_EQ(r.sequence.rest.F, mp.sequence.rest.F);
  EXPECT_EQ(r.sequence.frames.back(), mp.sequence.frames.back());
  EXPECT_EQ(r.original.F, seq.rest.F);
  EXPECT_EQ(r.mp_from_original.index, mp.mp_from_original.index);
  EXPECT_EQ(r.original_from_mp.weight, mp.original_from_mp.weight);
  EXPECT_DOUBLE_EQ(r.coarsening_rate, 0.2);
  // The thresholds come back bit for bit (with six decimals they did not), so the
  // file's thresholds divide the sequence as the original did.
  EXPECT_EQ(r.thresholds.t_low, mp.thresholds.t_low);
  EXPECT_EQ(r.thresholds.t_high, mp.thresholds.t_high);
  gp::MultiPrecisionConfig from_file = config;
  from_file.thresholds = r.thresholds;
  EXPECT_EQ(gp::makeMultiPrecision(seq, from_file).labels, mp.labels);
  EXPECT_EQ(r.sampling.samples, 4);
  EXPECT_NO_THROW(gp::loadSequence(path));  // still a sequence file for every sequence reader

  // A corrupted map is named.
  const std::string bad = gp_test::tmpPath("mp_bad.h5");
  {
    const gp::H5Reader in(path);
    gp::H5Writer out(bad);
    for (const char* name : {"rest_vertices", "faces", "positions", "mp_labels", "original_rest_vertices",
                             "original_faces", "original_degree", "mp_from_original_row_start", "mp_from_original_index",
                             "mp_from_original_weight", "original_from_mp_row_start", "original_from_mp_index"}) {
      const gp::H5Array a = in.read(name);
      out.writeDoubles(name, a.values.data(), a.dims);
    }
    std::vector<double> w = in.read("original_from_mp_weight").values;
    w[0] += 0.5;
    out.writeDoubles("original_from_mp_weight", w.data(), {w.size()});
    for (const char* a : {"fps", "t_low", "t_high", "samples", "interval_frames", "first_frame", "coarsening_rate"}) {
      out.setAttribute(a, in.attribute(a));
    }
    out.commit();
  }
  try {
    gp::loadMultiPrecision(bad);
    FAIL() << "accepted a corrupted map";
  } catch (const gp::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("original_from_mp"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sum to"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gp::loadMultiPrecision(gp_test::sourcePath("models/mannequin.h5")), gp::FileError);
}

TEST(MultiPrecisionCli, WritesTheFileOrNothing) {
  const std::string seq_path = gp_test::tmpPath("cli_seq.h5"), out = gp_test::tmpPath("cli_mp.h5");
  const std::string ply = gp_test::tmpPath("cli_mp.ply"), csv = gp_test::tmpPath("cli_mp.csv");
  gp::saveSequence(foldedSequence(), seq_path);
  std::remove(out.c_str());
  std::remove(csv.c_str());
  const std::string gp = std::string(GP_BIN_DIR) + "/gp multiprecision --in " + seq_path + " --out " + out;
  const auto run = [](const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); };
  // Bad input: exit non-zero and leave no file.
  EXPECT_NE(run(gp + " --samples 40"), 0);  // 40 samples do not fit in 5 frames
  EXPECT_NE(run(gp + " --samples 4 --t-low 0.1"), 0);
  EXPECT_NE(run(gp + " --samples 4 --low-fraction 0.8 --high-fraction 0.5"), 0);
  EXPECT_NE(run(std::string(GP_BIN_DIR) + "/gp multiprecision --in /nonexistent.h5 --out " + out), 0);
  EXPECT_FALSE(std::ifstream(out).good());
  ASSERT_EQ(run(gp + " --samples 4 --first-frame 1 --ply " + ply + " --table-csv " + csv), 0);
  const gp::MultiPrecisionSequence mp = gp::loadMultiPrecision(out);
  EXPECT_EQ(mp.sequence.frames.size(), 5u);
  EXPECT_EQ(mp.source_sequence, seq_path);
  std::ifstream table(csv);
  std::string header, row;
  std::getline(table, header);
  std::getline(table, row);
  EXPECT_EQ(header.rfind("scene,faces,vertices,frames,samples,", 0), 0u) << header;
  EXPECT_EQ(row.rfind("folded_sheet,", 0), 0u) << row;
  std::ifstream ply_file(ply);
  std::string magic;
  ply_file >> magic;
  EXPECT_EQ(magic, "ply");
}

}  // namespace
