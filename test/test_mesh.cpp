// Mesh utilities: curvature on analytic surfaces, topology checks, closest-point transfer between layers, the
// spatial order of points.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/mesh/curvature.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/mesh/mesh_transfer.h"
#include "garment_prediction/core/mesh/spatial_order.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/util/error.h"
#include "mesh_fixtures.h"

namespace {

using gp::MatrixX3dR;
using gp::TriangleMesh;
using gp_test::icosphere;
using gp_test::unitGrid;

/// A 0.6 m x 0.6 m grid bent around the y axis onto a cylinder of radius R (angle = x / R).
TriangleMesh cylinderPatch(int n, double R) {
  TriangleMesh m = gp::makeGrid(n, n, 0.6, 0.6, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  for (int i = 0; i < m.V.rows(); ++i) {
    const double a = m.V(i, 0) / R;
    m.V(i, 0) = R * std::sin(a);
    m.V(i, 2) = R * std::cos(a);
  }
  return m;
}

std::vector<int> interiorVertices(const gp::MeshTopology& t) {
  std::vector<int> v;
  for (int i = 0; i < t.num_vertices; ++i) {
    if (!t.border_vertex[i]) v.push_back(i);
  }
  return v;
}

double median(std::vector<double> x) {
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

/// RQ_C of one vertex with a regular closed 6-ring of radius r whose points lie on z = h(x, y).
double ringCurvature(double r, const std::function<double(double, double)>& h) {
  TriangleMesh m;
  m.V.resize(7, 3);
  m.V.row(0) << 0, 0, h(0, 0);
  m.F.resize(6, 3);
  for (int k = 0; k < 6; ++k) {
    const double x = r * std::cos(k * M_PI / 3 + 0.3), y = r * std::sin(k * M_PI / 3 + 0.3);
    m.V.row(1 + k) << x, y, h(x, y);
    m.F.row(k) << 0, 1 + k, 1 + (k + 1) % 6;
  }
  return gp::rayleighQuotientCurvature(m.V, m.F, gp::buildTopology(m.F, 7))[0];
}

TEST(Curvature, PlaneIsFlatInsideAndOnTheBorder) {
  const TriangleMesh m = unitGrid(12);
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  const Eigen::VectorXd K = gp::gaussianCurvature(m.V, m.F, t), rq = gp::rayleighQuotientCurvature(m.V, m.F, t);
  for (int i = 0; i < K.size(); ++i) {
    const bool corner = (m.V(i, 0) == 0.0 || m.V(i, 0) == 1.0) && (m.V(i, 1) == 0.0 || m.V(i, 1) == 1.0);
    if (!corner) EXPECT_LT(std::abs(K[i]), 1e-9) << "vertex " << i;  // inside and along the straight borders
  }
  EXPECT_GT(K[0], 0.0);  // a corner turns by pi / 2
  EXPECT_LT(rq.maxCoeff(), 1e-12);
}

TEST(Curvature, SphereGaussianCurvatureIsOneOverRSquared) {
  const double R = 0.3;
  const TriangleMesh m = icosphere(R, 3);  // 642 vertices
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  const Eigen::VectorXd K = gp::gaussianCurvature(m.V, m.F, t);
  std::vector<double> rel;
  for (int i = 0; i < K.size(); ++i) rel.push_back(std::abs(K[i] * R * R - 1.0));
  EXPECT_LT(*std::max_element(rel.begin(), rel.end()), 0.01);  // measured 0.51 %
  // Gauss-Bonnet on the curvature itself: K times the area it was computed with integrates to 4 pi (a wrong angle
  // sum, border rule or a K divided by another area fails), and the mixed areas tile the sphere (a wrong Voronoi
  // weight, swapped cotangents or a lost factor, fails; barycentric areas would tile too, and the 0.51 % bound on
  // K above is what speaks for Meyer's areas).
  const Eigen::VectorXd A = gp::mixedVoronoiAreas(m.V, m.F);
  EXPECT_NEAR(K.dot(A), 4 * M_PI, 1e-9);
  EXPECT_NEAR(A.sum(), gp::surfaceArea(m), 1e-12);
  const Eigen::VectorXd rq = gp::rayleighQuotientCurvature(m.V, m.F, t);
  EXPECT_GT(rq.minCoeff(), 0.0);  // every vertex of a sphere reads as bent
}

TEST(Curvature, CylinderHasNoGaussianCurvatureAndRayleighGrowsWithCurvature) {
  const TriangleMesh wide = cylinderPatch(25, 0.4), narrow = cylinderPatch(25, 0.2);
  const gp::MeshTopology t = gp::buildTopology(wide.F, wide.V.rows());
  const Eigen::VectorXd K = gp::gaussianCurvature(wide.V, wide.F, t);
  const std::vector<int> inside = interiorVertices(t);
  std::vector<double> rq_wide, rq_narrow;
  const Eigen::VectorXd a = gp::rayleighQuotientCurvature(wide.V, wide.F, t);
  const Eigen::VectorXd b = gp::rayleighQuotientCurvature(narrow.V, narrow.F, t);
  for (const int i : inside) {
    EXPECT_LT(std::abs(K[i]), 1e-6) << "vertex " << i;  // the triangulated cylinder unrolls flat
    rq_wide.push_back(a[i]);
    rq_narrow.push_back(b[i]);
  }
  // Same grid, twice the curvature relative to the ring: RQ_C scales with (r / R)^2, about 4x.
  const double ratio = median(rq_narrow) / median(rq_wide);
  EXPECT_GT(ratio, 3.5);
  EXPECT_LT(ratio, 4.5);
}

TEST(Curvature, SaddleGaussianCurvatureAtTheOrigin) {
  // z = x^2 - y^2: K = -4 / (1 + 4x^2 + 4y^2)^2, -4 at the origin.
  const int n = 41;
  TriangleMesh m = gp::makeGrid(n, n, 0.4, 0.4, Eigen::Vector3d(-0.2, -0.2, 0), Eigen::Vector3d::UnitX(),
                                Eigen::Vector3d::UnitY());
  for (int i = 0; i < m.V.rows(); ++i) m.V(i, 2) = m.V(i, 0) * m.V(i, 0) - m.V(i, 1) * m.V(i, 1);
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  const Eigen::VectorXd K = gp::gaussianCurvature(m.V, m.F, t);
  const int centre = (n / 2) * n + n / 2;
  ASSERT_NEAR(m.V.row(centre).norm(), 0.0, 1e-12);
  EXPECT_NEAR(K[centre], -4.0, 0.01);  // measured -3.9988
  for (const int i : interiorVertices(t)) {
    const double x = m.V(i, 0), y = m.V(i, 1), exact = -4.0 / std::pow(1 + 4 * x * x + 4 * y * y, 2);
    EXPECT_NEAR(K[i], exact, 0.05 * 4.0) << "vertex " << i;  // worst measured 0.14
  }
}

TEST(Curvature, RayleighQuotientOfARegularRingMatchesItsAnalyticValue) {
  // Leading order in r / R for a closed regular 6-ring (curvature.h): sphere 6/84, cylinder 6.75/84, saddle 1/4.
  const double R = 1.0, r = 0.05, s = (r / R) * (r / R);
  const double sphere = ringCurvature(r, [R](double x, double y) { return std::sqrt(R * R - x * x - y * y); });
  const double cylinder = ringCurvature(r, [R](double x, double) { return std::sqrt(R * R - x * x); });
  const double saddle = ringCurvature(r, [R](double x, double y) { return (x * x - y * y) / (2 * R); });
  EXPECT_NEAR(sphere / s, 6.0 / 84.0, 0.03 * 6.0 / 84.0);
  EXPECT_NEAR(cylinder / s, 6.75 / 84.0, 0.03 * 6.75 / 84.0);
  EXPECT_NEAR(saddle / s, 0.25, 0.03 * 0.25);
  EXPECT_NEAR(ringCurvature(r, [](double, double) { return 0.0; }), 0.0, 1e-15);
}

TEST(Curvature, DegenerateAndSliverFacesGiveFiniteValues) {
  TriangleMesh m = unitGrid(6);
  m.V.row(14) = m.V.row(15);         // a collapsed edge: two zero-area faces
  m.V.row(8) = m.V.row(9);           // and another
  m.V(20, 2) = 1e-13;                // a near-flat bump
  // A sliver: vertex 27 pushed to within 1e-9 m of the line through its neighbours 26 and 28, lifted by 1e-9 m,
  // so the faces beside it have an angle of almost pi and areas near 1e-10 m^2.
  m.V(27, 1) = m.V(26, 1) + 1e-9;
  m.V(27, 2) = 1e-9;
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  EXPECT_TRUE(gp::gaussianCurvature(m.V, m.F, t).allFinite());
  EXPECT_TRUE(gp::rayleighQuotientCurvature(m.V, m.F, t).allFinite());
  EXPECT_NEAR(gp::mixedVoronoiAreas(m.V, m.F).sum(), gp::surfaceArea(m), 1e-12);  // obtuse slivers still tile
  MatrixX3dR same = MatrixX3dR::Zero(m.V.rows(), 3);  // everything in one point
  EXPECT_TRUE(gp::gaussianCurvature(same, m.F, t).allFinite());
  EXPECT_EQ(gp::rayleighQuotientCurvature(same, m.F, t).maxCoeff(), 0.0);
}

TEST(Curvature, ACrumpledVertexIsBoundedByTheMeshResolution) {
  // Vertex 14's ring shrunk onto it (1e-6 of its size) and lifted into a cone: areas of ~1e-13 m^2, a deficit of
  // about 2 pi. With the 1e-18 m^2 face cut-off alone K was ~1e13; the area floor bounds it by the mean vertex area.
  TriangleMesh m = unitGrid(6);
  const gp::MeshTopology t = gp::buildTopology(m.F, m.V.rows());
  const Eigen::RowVector3d c = m.V.row(14);
  for (int r = t.ring_start[14]; r < t.ring_start[15]; ++r) {
    const int j = t.ring[r];
    m.V.row(j) = c + 1e-6 * (m.V.row(j) - c);
  }
  m.V(14, 2) = 1e-5;
  const Eigen::VectorXd K = gp::gaussianCurvature(m.V, m.F, t);
  const double bound = 2 * M_PI / (gp::kCrumpledAreaFraction * gp::surfaceArea(m) / m.V.rows());
  EXPECT_GT(std::abs(K[14]), 0.5 * bound) << "the cone must still read as strongly curved";
  EXPECT_LE(K.cwiseAbs().maxCoeff(), bound * (1 + 1e-12));
}

TEST(MeshTopology, RejectsNonManifoldAndMisorientedInput) {
  gp::MatrixX3iR F(3, 3);
  F << 0, 1, 2, 1, 0, 3, 0, 1, 4;  // edge (0, 1) in three faces
  try {
    gp::buildTopology(F, 5);
    FAIL() << "accepted a non-manifold edge";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("edge (0, 1) is shared by 3 faces"), std::string::npos) << e.what();
  }
  gp::MatrixX3iR G(2, 3);
  G << 0, 1, 2, 0, 1, 3;  // both faces use 0 -> 1
  EXPECT_THROW(gp::buildTopology(G, 4), gp::InputError);
  gp::MatrixX3iR bowtie(2, 3);
  bowtie << 0, 1, 2, 0, 3, 4;  // two fans at vertex 0
  try {
    gp::buildTopology(bowtie, 5);
    FAIL() << "accepted a bowtie vertex";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 0"), std::string::npos) << e.what();
  }
  gp::MatrixX3iR out_of_range(1, 3);
  out_of_range << 0, 1, 7;
  EXPECT_THROW(gp::buildTopology(out_of_range, 3), gp::InputError);
  const TriangleMesh grid = unitGrid(5);
  const gp::MeshTopology t = gp::buildTopology(grid.F, grid.V.rows());
  EXPECT_EQ(t.numEdges(), 4 * 5 * 2 + 4 * 4);  // horizontal + vertical + diagonals
}

TEST(MeshTransfer, ClosestPointsKeepToTheirOwnLayer) {
  // Two sheets 3 mm apart facing away from each other (a folded hem): points of the upper sheet pushed 2 mm down
  // are nearer the lower sheet, but with their normals they stay on their own.
  TriangleMesh two = unitGrid(10);
  const int n = static_cast<int>(two.V.rows()), nf = static_cast<int>(two.F.rows());
  two.V.conservativeResize(2 * n, 3);
  two.F.conservativeResize(2 * nf, 3);
  for (int i = 0; i < n; ++i) two.V.row(n + i) = two.V.row(i) - Eigen::RowVector3d(0, 0, 0.003);
  for (int f = 0; f < nf; ++f) two.F.row(nf + f) << n + two.F(f, 0), n + two.F(f, 2), n + two.F(f, 1);
  MatrixX3dR P(3, 3), N(3, 3);
  P << 0.31, 0.42, -0.002, 0.55, 0.5, -0.0025, 0.8, 0.13, -0.002;
  N.setZero();
  N.col(2).setOnes();  // facing up, like the upper sheet
  const gp::MeshTransfer plain = gp::closestPointTransfer(two, P);
  const gp::MeshTransfer layered = gp::closestPointTransfer(two, P, N, 0.02);
  for (int r = 0; r < 3; ++r) {
    for (int k = plain.row_start[r]; k < plain.row_start[r + 1]; ++k) EXPECT_GE(plain.index[k], n);  // the wrong layer
    for (int k = layered.row_start[r]; k < layered.row_start[r + 1]; ++k) EXPECT_LT(layered.index[k], n);
  }
  EXPECT_THROW(gp::closestPointTransfer(two, P, MatrixX3dR(2, 3), 0.02), gp::InputError);
}

TEST(MortonOrder, IsAPermutationWhoseQuartersAreCompactRegions) {
  // Points of a 16 x 16 grid in a shuffled order: along the curve, each quarter of them is one quadrant of the
  // grid (a wrong order, the identity or a sort by one axis, gives quarters spread over the grid), and every
  // index appears once; a non-finite point does not break it.
  const int n = 16;
  std::vector<int> shuffled(n * n);
  std::iota(shuffled.begin(), shuffled.end(), 0);
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(3));
  gp::MatrixX3dR X(n * n, 3);
  for (int k = 0; k < n * n; ++k) X.row(k) << shuffled[k] % n, shuffled[k] / n, 0.0;
  const std::vector<int> order = gp::mortonOrder(X);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < n * n; ++k) ASSERT_EQ(sorted[k], k);
  for (int q = 0; q < 4; ++q) {
    Eigen::RowVector3d lo = X.row(order[q * n * n / 4]), hi = lo;
    for (int k = q * n * n / 4; k < (q + 1) * n * n / 4; ++k) {
      lo = lo.cwiseMin(X.row(order[k]));
      hi = hi.cwiseMax(X.row(order[k]));
    }
    EXPECT_LE((hi - lo).maxCoeff(), n / 2 - 1) << "quarter " << q << " spans " << lo << " to " << hi;
  }
  // A non-finite point takes the low side; the others keep their order.
  X(5, 1) = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> with_nan = gp::mortonOrder(X);
  std::vector<int> rest_of = with_nan;
  rest_of.erase(std::remove(rest_of.begin(), rest_of.end(), 5), rest_of.end());
  std::vector<int> expected = order;
  expected.erase(std::remove(expected.begin(), expected.end(), 5), expected.end());
  EXPECT_EQ(rest_of, expected);
  std::sort(with_nan.begin(), with_nan.end());
  for (int k = 0; k < n * n; ++k) ASSERT_EQ(with_nan[k], k);
}

}  // namespace
