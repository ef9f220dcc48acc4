// The truth's own figures and search: self-contact pairs (against a brute-force search), CGAL's self-intersection
// count, edge strain against the rest mesh, the sequence's pre-roll marker, and the garment fitted to its body.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "garment_prediction/core/body/arm_clearance.h"
#include "garment_prediction/core/garment/garment_skinner.h"
#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/mesh/self_intersection.h"
#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/physics/cloth_quality.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_solver.h"
#include "garment_prediction/core/physics/layered_grading.h"
#include "garment_prediction/core/physics/contour_untangling.h"
#include "garment_prediction/core/physics/edge_face_crossings.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/physics/self_contact.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "malloc_count.h"
#include "test_util.h"

namespace {

/// A grid of nx x ny vertices, `spacing` apart, crumpled by seeded noise of `noise_m` in every coordinate.
gp::TriangleMesh crumpledGrid(int nx, int ny, double spacing, double noise_m, unsigned seed) {
  gp::TriangleMesh m = gp::makeGrid(nx, ny, spacing * (nx - 1), spacing * (ny - 1), Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise_m, noise_m);
  for (int i = 0; i < m.V.rows(); ++i) m.V.row(i) += Eigen::RowVector3d(u(rng), u(rng), u(rng));
  return m;
}

/// Two copies of `m`, the second moved by `offset`, as one mesh.
gp::TriangleMesh twoLayers(const gp::TriangleMesh& m, const Eigen::Vector3d& offset) {
  gp::TriangleMesh out;
  const int n = static_cast<int>(m.V.rows());
  out.V.resize(2 * n, 3);
  out.V.topRows(n) = m.V;
  out.V.bottomRows(n) = m.V.rowwise() + offset.transpose();
  out.F.resize(2 * m.F.rows(), 3);
  out.F.topRows(m.F.rows()) = m.F;
  out.F.bottomRows(m.F.rows()) = m.F.array() + n;
  return out;
}

TEST(SelfContact, FindsExactlyTheBruteForcePairs) {
  // Two crumpled layers 3 mm apart: every pair within 4 mm, as an all-pairs search finds them (a hash that missed
  // a neighbouring cell, or a box not grown by the radius, loses pairs here; counting a pair in each cell its boxes
  // share adds some), on one thread and on two.
  const gp::TriangleMesh m = twoLayers(crumpledGrid(12, 10, 0.01, 0.002, 7), Eigen::Vector3d(0.002, 0.001, 0.003));
  const double r = 0.004;
  gp::SelfContactFinder finder(m.F, static_cast<int>(m.V.rows()));
  finder.find(m.V, r, 2);
  std::vector<std::pair<int, int>> vt_list;
  std::set<std::pair<int, int>> vt, vt_brute;
  for (const auto& c : finder.pointTriangle()) {
    vt_list.push_back({c.vertex, c.face});
    vt.insert({c.vertex, c.face});
    const Eigen::Vector3d q = c.barycentric[0] * m.V.row(m.F(c.face, 0)).transpose() +
                              c.barycentric[1] * m.V.row(m.F(c.face, 1)).transpose() +
                              c.barycentric[2] * m.V.row(m.F(c.face, 2)).transpose();
    EXPECT_NEAR((q - m.V.row(c.vertex).transpose()).norm(), c.distance_m, 1e-12);
  }
  for (int i = 0; i < m.V.rows(); ++i) {
    for (int f = 0; f < m.F.rows(); ++f) {
      if (m.F(f, 0) == i || m.F(f, 1) == i || m.F(f, 2) == i) continue;
      const Eigen::Vector3d p = m.V.row(i), a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
      const Eigen::Vector3d w = gp::closestPointBarycentric(p, a, b, c);
      if ((p - (w[0] * a + w[1] * b + w[2] * c)).norm() < r) vt_brute.insert({i, f});
    }
  }
  EXPECT_GT(vt_brute.size(), m.V.rows() / 2);
  EXPECT_EQ(vt, vt_brute);
  EXPECT_EQ(vt_list.size(), vt.size());  // each pair once
  EXPECT_TRUE(std::is_sorted(vt_list.begin(), vt_list.end()));

  std::vector<std::pair<int, int>> ee_list;
  std::set<std::pair<int, int>> ee, ee_brute;
  for (const auto& c : finder.edgeEdge()) ee.insert({c.edge_a, c.edge_b}), ee_list.push_back({c.edge_a, c.edge_b});
  const auto& E = finder.edges();
  for (size_t e = 0; e < E.size(); ++e) {
    for (size_t g = e + 1; g < E.size(); ++g) {
      if (E[e][0] == E[g][0] || E[e][0] == E[g][1] || E[e][1] == E[g][0] || E[e][1] == E[g][1]) continue;
      const Eigen::Vector3d p0 = m.V.row(E[e][0]), p1 = m.V.row(E[e][1]), q0 = m.V.row(E[g][0]), q1 = m.V.row(E[g][1]);
      const Eigen::Vector2d st = gp::closestSegmentParameters(p0, p1, q0, q1);
      if (((p0 + st[0] * (p1 - p0)) - (q0 + st[1] * (q1 - q0))).norm() < r) ee_brute.insert({int(e), int(g)});
    }
  }
  EXPECT_GT(ee_brute.size(), E.size() / 2);
  EXPECT_EQ(ee, ee_brute);
  EXPECT_EQ(ee_list.size(), ee.size());
  EXPECT_TRUE(std::is_sorted(ee_list.begin(), ee_list.end()));
  // One thread: the same pairs in the same order.
  gp::SelfContactFinder one(m.F, static_cast<int>(m.V.rows()));
  one.find(m.V, r, 1);
  ASSERT_EQ(one.pointTriangle().size(), finder.pointTriangle().size());
  for (size_t k = 0; k < vt_list.size(); ++k) EXPECT_EQ(one.pointTriangle()[k].face, vt_list[k].second);
  ASSERT_EQ(one.edgeEdge().size(), ee_list.size());
}

TEST(SelfContact, LeavesOutItsOwnStructureAndFarLayers) {
  // One flat sheet: every vertex is within the radius of its own triangles and edges, none of which is contact.
  const gp::TriangleMesh flat = crumpledGrid(8, 8, 0.01, 0.0, 1);
  gp::SelfContactFinder finder(flat.F, static_cast<int>(flat.V.rows()));
  finder.find(flat.V, 0.004);
  EXPECT_TRUE(finder.pointTriangle().empty());
  EXPECT_TRUE(finder.edgeEdge().empty());
  // Two layers 6 mm apart, radius 4 mm: nothing.
  const gp::TriangleMesh far = twoLayers(flat, Eigen::Vector3d(0, 0, 0.006));
  gp::SelfContactFinder far_finder(far.F, static_cast<int>(far.V.rows()));
  far_finder.find(far.V, 0.004);
  EXPECT_TRUE(far_finder.pointTriangle().empty());
  EXPECT_TRUE(far_finder.edgeEdge().empty());
  EXPECT_THROW(far_finder.find(flat.V, 0.004), gp::InputError);  // wrong row count
}

TEST(SelfContact, SegmentParametersOfCrossingAndParallelSegments) {
  // Crossing at right angles 1 cm apart: the middles.
  const Eigen::Vector2d st = gp::closestSegmentParameters({-1, 0, 0}, {1, 0, 0}, {0, -1, 0.01}, {0, 1, 0.01});
  EXPECT_NEAR(st[0], 0.5, 1e-12);
  EXPECT_NEAR(st[1], 0.5, 1e-12);
  // Past the end of one: clamped to it.
  const Eigen::Vector2d end = gp::closestSegmentParameters({0, 0, 0}, {1, 0, 0}, {2, -1, 0}, {2, 1, 0});
  EXPECT_DOUBLE_EQ(end[0], 1.0);
  EXPECT_NEAR(end[1], 0.5, 1e-12);
  // Parallel, overlapping: a pair at the true distance.
  const Eigen::Vector3d p0(0, 0, 0), p1(1, 0, 0), q0(0.5, 0.2, 0), q1(1.5, 0.2, 0);
  const Eigen::Vector2d par = gp::closestSegmentParameters(p0, p1, q0, q1);
  EXPECT_NEAR(((p0 + par[0] * (p1 - p0)) - (q0 + par[1] * (q1 - q0))).norm(), 0.2, 1e-12);
}

TEST(SelfIntersection, CountsCrossingFacesOnly) {
  const gp::TriangleMesh flat = crumpledGrid(6, 6, 0.01, 0.0, 1);
  EXPECT_EQ(gp::countSelfIntersections(flat.V, flat.F), 0);
  // Two layers apart: none; the second layer tilted through the first: pairs, and faces in them.
  const gp::TriangleMesh apart = twoLayers(flat, Eigen::Vector3d(0, 0, 0.003));
  EXPECT_EQ(gp::countSelfIntersections(apart.V, apart.F), 0);
  gp::TriangleMesh crossing = apart;
  const int n = static_cast<int>(flat.V.rows());
  for (int i = n; i < 2 * n; ++i) crossing.V(i, 2) = 0.02 * (crossing.V(i, 0) - 0.025);  // through z = 0 at x = 2.5 cm
  long faces = 0;
  const long pairs = gp::countSelfIntersections(crossing.V, crossing.F, &faces);
  EXPECT_GT(pairs, 0);
  EXPECT_GE(faces, 2);
  EXPECT_LE(faces, 2 * pairs);
  // One sheet folded back onto itself: the folded half just under the other is no intersection; the same half
  // rising through it is.
  gp::TriangleMesh folded = flat, through = flat;
  for (int i = 0; i < n; ++i) {
    const double x = flat.V(i, 0);
    if (x > 0.025) {
      folded.V(i, 0) = through.V(i, 0) = 0.05 - x;
      folded.V(i, 2) = -0.002;
      through.V(i, 2) = -0.002 + 0.2 * (x - 0.025);
    }
  }
  EXPECT_EQ(gp::countSelfIntersections(folded.V, folded.F), 0);
  EXPECT_GT(gp::countSelfIntersections(through.V, through.F), 0);
  EXPECT_THROW(gp::countSelfIntersections(gp::MatrixX3dR::Constant(4, 3, NAN), gp_test::quad(gp::MatrixX3dR::Zero(4, 3)).F),
               gp::InputError);
}

TEST(ClothQuality, CountsTornEdgesAgainstTheRestLengths) {
  const gp::TriangleMesh rest = crumpledGrid(5, 4, 0.01, 0.0, 1);
  gp::ClothQualityMeter meter(rest);
  const gp::ClothQuality same = meter.measure(rest.V, true);
  EXPECT_EQ(same.edges_over_2, 0);
  EXPECT_EQ(same.max_strain, 0.0);
  EXPECT_EQ(same.self_intersections, 0);
  // Stretched 2.5x along x: the 4 x 4 horizontal edges and the 12 diagonals (sqrt(2.5^2 + 1) / sqrt(2) = 1.9x) are
  // over 1.5x, the horizontal ones alone over 2x; the vertical ones are not stretched.
  gp::MatrixX3dR X = rest.V;
  X.col(0) *= 2.5;
  const gp::ClothQuality q = meter.measure(X, false);
  EXPECT_EQ(q.edges_over_2, 16);
  EXPECT_EQ(q.edges_over_1_5, 28);
  EXPECT_NEAR(q.max_strain, 1.5, 1e-12);
  EXPECT_EQ(q.self_intersections, -1);
  EXPECT_THROW(meter.measure(X.topRows(3), false), gp::InputError);
}

TEST(ClothSequence, RecordsTheFirstMotionFrameAndReadsOldFilesAsZero) {
  gp::ClothSequence s;
  s.rest = crumpledGrid(3, 3, 0.01, 0.0, 1);
  s.fps = 30;
  for (int t = 0; t < 4; ++t) s.frames.push_back(s.rest.V.cast<float>());
  s.first_motion_frame = 3;
  const std::string path = gp_test::tmpPath("first_motion.h5");
  gp::saveSequence(s, path);
  const gp::ClothSequence back = gp::loadSequence(path);
  EXPECT_EQ(back.first_motion_frame, 3);
  EXPECT_TRUE(back.first_motion_frame_recorded);
  s.first_motion_frame = 5;
  EXPECT_THROW(gp::saveSequence(s, gp_test::tmpPath("first_motion_bad.h5")), gp::InputError);
  // A file without the attribute (made before it): 0, and said so; one whose attribute is not a frame count: refused.
  auto writeOld = [&](const std::string& name, const std::string& first) {
    gp::H5Writer out(gp_test::tmpPath(name));
    std::vector<float> positions;
    for (const auto& f : s.frames) positions.insert(positions.end(), f.data(), f.data() + f.size());
    out.writeDoubles("rest_vertices", s.rest.V.data(), {static_cast<size_t>(s.rest.V.rows()), 3});
    out.writeInts("faces", s.rest.F.data(), {static_cast<size_t>(s.rest.F.rows()), 3});
    out.writeFloats("positions", positions.data(), {s.frames.size(), static_cast<size_t>(s.rest.V.rows()), 3});
    out.setAttribute("fps", 30.0);
    if (!first.empty()) out.setAttribute("first_motion_frame", first);
    out.commit();
  };
  writeOld("first_motion_old.h5", "");
  const gp::ClothSequence old = gp::loadSequence(gp_test::tmpPath("first_motion_old.h5"));
  EXPECT_EQ(old.first_motion_frame, 0);
  EXPECT_FALSE(old.first_motion_frame_recorded);
  writeOld("first_motion_junk.h5", "3x");
  EXPECT_THROW(gp::loadSequence(gp_test::tmpPath("first_motion_junk.h5")), gp::FileError);
}

/// The long sleeves' scene on a broad body (the training plan's shape 0), fitted or not, before its first step.
gp::SceneConfig broadBodyScene(bool fit) {
  gp::SceneConfig c = gp::loadScene(gp_test::sourcePath("config/scenes/long_sleeves.yaml"), gp_test::sourcePath(""));
  gp::Betas b = gp::Betas::Zero();
  b[0] = 0.8, b[1] = 0.5, b[2] = 0.6, b[5] = 1.0, b[6] = -0.8;
  c.betas = b;
  c.motion = "procedural:walk";
  c.fit_to_body = fit;
  c.settle_s = 0.5;
  return c;
}

TEST(ClothScene, FitsTheGarmentToTheBodyItIsSimulatedOn) {
  // Fitted: the garment's rest state is graded to the broad body, so its start is outside the body by about the
  // garment's ease; bound at the broad body as it is (the old way), the template's shirt starts inside it.
  int inside[2] = {0, 0};
  for (const bool fit : {true, false}) {
    const gp::ClothScene scene(broadBodyScene(fit));
    EXPECT_EQ(scene.restMesh().V, scene.solver().positions());
    auto collider = gp::makeBodyCollider(*scene.body());
    collider->setPose(scene.body()->skeleton(*scene.bodyPose()).skinning);
    const gp::MatrixX3dR& X = scene.solver().positions();
    collider->selectCandidates(X, 0.05);
    for (int i = 0; i < X.rows(); ++i) {
      gp::BodyContact c;
      if (collider->query(i, X.row(i).transpose(), c) && c.distance_m < 0.002) ++inside[fit ? 0 : 1];
    }
    EXPECT_EQ(scene.firstMotionFrame(), 45);  // 1 s ramp and 0.5 s hold at 30 Hz
  }
  EXPECT_LT(inside[0], 20);
  EXPECT_GT(inside[1], 200);
}

/// A 20 cm sheet (n x n vertices) in the plane z = 0 and above it one at z = 5 mm whose centre is dented `dent_m`
/// down (a bowl of radius 4 cm), as one mesh: the flat sheet's vertices first.
gp::TriangleMesh dentedPair(int n, double dent_m) {
  const gp::TriangleMesh a = gp::makeGrid(n, n, 0.2, 0.2, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                          Eigen::Vector3d::UnitY());
  gp::TriangleMesh m;
  m.V.resize(2 * a.V.rows(), 3);
  m.F.resize(2 * a.F.rows(), 3);
  gp::MatrixX3dR top = a.V;
  for (int i = 0; i < top.rows(); ++i) {
    const double r2 = (top.row(i).head<2>() - Eigen::RowVector2d(0.1, 0.1)).squaredNorm();
    top(i, 2) = 0.005 - dent_m * std::max(0.0, 1.0 - r2 / (0.04 * 0.04));
  }
  m.V << a.V, top;
  m.F << a.F, a.F.array() + static_cast<int>(a.V.rows());
  return m;
}

TEST(EdgeFaceCrossings, AreTheFacePairsCgalFindsCrossing) {
  // Each face pair that CGAL finds intersecting (and sharing no vertex) has an edge of one through the other, and
  // each crossing found is such a pair: the same set. Fails on a broad phase that misses faces in an edge's cells,
  // a narrow phase that misses rims, or crossings counted per cell.
  gp::TriangleMesh m = dentedPair(21, 0.012);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.001, 0.001);
  for (int i = 0; i < m.V.rows(); ++i) m.V(i, 2) += jitter(rng);
  gp::EdgeFaceCrossings finder(m.F, static_cast<int>(m.V.rows()));
  std::set<std::pair<int, int>> ours;
  for (const gp::EdgeFaceCrossing& c : finder.find(m.V)) {
    for (const int f : finder.edgeFaces()[c.edge]) {
      if (f >= 0) ours.insert({std::min(f, c.face), std::max(f, c.face)});
    }
  }
  std::set<std::pair<int, int>> cgal;
  for (const auto& [f, g] : gp::selfIntersectingFacePairs(m.V, m.F)) {
    bool shared = false;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) shared |= m.F(f, a) == m.F(g, b);
    }
    if (!shared) cgal.insert({f, g});
  }
  ASSERT_GT(cgal.size(), 20u);
  // A face of the crossing edge that does not itself meet the face (the edge pierces it at its rim) is in ours only.
  for (const auto& pair : cgal) EXPECT_TRUE(ours.count(pair)) << pair.first << " " << pair.second;
  int extra = 0;
  for (const auto& pair : ours) extra += !cgal.count(pair);
  EXPECT_LE(extra, static_cast<int>(ours.size()) / 10);
  // On two threads, the same crossings in the same order (the mesh's edges are several of the search's runs).
  const std::vector<gp::EdgeFaceCrossing> one = finder.find(m.V);
  const std::vector<gp::EdgeFaceCrossing> two = gp::EdgeFaceCrossings(m.F, static_cast<int>(m.V.rows())).find(m.V, 2);
  ASSERT_GT(finder.edges().size(), 2048u);
  ASSERT_EQ(one.size(), two.size());
  for (size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].edge, two[k].edge);
    EXPECT_EQ(one[k].face, two[k].face);
    EXPECT_EQ(one[k].t, two[k].t);
  }
  EXPECT_TRUE(gp::EdgeFaceCrossings(m.F, static_cast<int>(m.V.rows())).find(dentedPair(21, 0.0).V).empty());
  EXPECT_THROW(finder.find(m.V.topRows(10)), gp::InputError);
}

TEST(EdgeFaceCrossings, AnUpdateAfterSomeVerticesMovedIsAFreshSearch) {
  // Rounds of moving a few vertices of two crossed sheets: update() gives what a fresh search gives, pair for pair
  // and bit for bit. Fails on an update that keeps a crossing whose vertices moved, or tests the moved edges only
  // (an unmoved edge through a face that moved onto it is missed: counted below, so the case is exercised).
  gp::TriangleMesh m = dentedPair(21, 0.012);
  const int n = static_cast<int>(m.V.rows());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.001, 0.001), move(-0.004, 0.004), pick(0.0, 1.0);
  for (int i = 0; i < n; ++i) m.V(i, 2) += jitter(rng);
  gp::EdgeFaceCrossings finder(m.F, n);
  gp::MatrixX3dR X = m.V;
  std::vector<gp::EdgeFaceCrossing> last = finder.find(X);
  int unmoved_edge_through_moved_face = 0, changed = 0;
  for (int round = 0; round < 12; ++round) {
    std::vector<char> moved(n, 0);
    for (int i = 0; i < n; ++i) {
      if (pick(rng) < 0.08) {
        moved[i] = 1;
        X.row(i) += Eigen::RowVector3d(move(rng), move(rng), move(rng));
      }
    }
    const std::vector<gp::EdgeFaceCrossing> updated = finder.update(X, moved);
    gp::EdgeFaceCrossings fresh_finder(m.F, n);
    const std::vector<gp::EdgeFaceCrossing> fresh = fresh_finder.find(X);
    ASSERT_EQ(updated.size(), fresh.size()) << "round " << round;
    for (size_t k = 0; k < fresh.size(); ++k) {
      EXPECT_EQ(updated[k].edge, fresh[k].edge);
      EXPECT_EQ(updated[k].face, fresh[k].face);
      EXPECT_EQ(updated[k].t, fresh[k].t);
    }
    std::set<std::pair<int, int>> before;
    for (const gp::EdgeFaceCrossing& c : last) before.insert({c.edge, c.face});
    for (const gp::EdgeFaceCrossing& c : fresh) {
      if (before.count({c.edge, c.face})) continue;
      ++changed;
      const auto [a, b] = finder.edges()[c.edge];
      const bool face_moved = moved[m.F(c.face, 0)] || moved[m.F(c.face, 1)] || moved[m.F(c.face, 2)];
      unmoved_edge_through_moved_face += !moved[a] && !moved[b] && face_moved;
    }
    last = fresh;
  }
  EXPECT_GT(changed, 10);
  EXPECT_GT(unmoved_edge_through_moved_face, 0);
  EXPECT_THROW(finder.update(X, std::vector<char>(n - 1, 0)), gp::InputError);
}

TEST(ContourUntangling, LiftsADentBackThroughTheSheetItPassedAndLeavesTheRest) {
  // The upper sheet's dent has passed 7 mm through the flat one (a closed contour): shortening the contour takes it
  // back. Fails with the direction's sign turned (the dent goes deeper) or without the normal term (the sheets
  // slide sideways and stay crossed).
  gp::TriangleMesh m = dentedPair(21, 0.012);
  const int n = static_cast<int>(m.V.rows()) / 2;
  gp::EdgeFaceCrossings finder(m.F, static_cast<int>(m.V.rows()));
  ASSERT_GT(gp::countSelfIntersections(m.V, m.F), 0);
  std::vector<char> fixed(m.V.rows(), 0);
  fixed[0] = fixed[n] = 1;  // two corners, far from the dent
  gp::UntangleConfig config;
  config.rounds = 80;
  gp::MatrixX3dR X = m.V;
  EXPECT_GT(gp::untangleCrossings(X, finder, config, &fixed), 0);
  EXPECT_EQ(gp::countSelfIntersections(X, m.F), 0);
  EXPECT_TRUE(finder.find(X).empty());
  EXPECT_EQ(X.row(0), m.V.row(0));
  EXPECT_EQ(X.row(n), m.V.row(n));
  // The upper sheet's centre is above the flat one again.
  const int centre = n + 10 * 21 + 10;
  EXPECT_GT(X(centre, 2), X(centre - n, 2));
  // Nothing crossing: nothing moved.
  const gp::TriangleMesh apart = dentedPair(21, 0.003);
  gp::MatrixX3dR Y = apart.V;
  EXPECT_EQ(gp::untangleCrossings(Y, finder, config), 0);
  EXPECT_TRUE(Y == apart.V);
  config.step_m = 0.0;
  EXPECT_THROW(gp::untangleCrossings(Y, finder, config), gp::InputError);
}

/// Two 20 cm sheets (11 x 11 vertices) in planes z = 0 and z = 1 cm, as one mesh: the lower's vertices first.
gp::TriangleMesh twoSheets() {
  const gp::TriangleMesh a = gp::makeGrid(11, 11, 0.2, 0.2, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(),
                                          Eigen::Vector3d::UnitY());
  gp::TriangleMesh m;
  m.V.resize(2 * a.V.rows(), 3);
  m.F.resize(2 * a.F.rows(), 3);
  m.V << a.V, a.V.rowwise() + Eigen::RowVector3d(0.0, 0.0, 0.01);
  m.F << a.F, a.F.array() + static_cast<int>(a.V.rows());
  return m;
}

TEST(LayeredGrading, ALayerMovedThroughAnotherStopsBesideIt) {
  // The upper sheet's far half moved 2 cm down (through the lower), the lower kept: moved straight, they cross; graded
  // in steps each stays on its side (fails if a pair's side is taken where it ends, or if nothing is projected), and
  // the upper's near half, which meets nothing, goes where it was sent.
  const gp::TriangleMesh from = twoSheets();
  const int n = static_cast<int>(from.V.rows()) / 2;
  gp::MatrixX3dR to = from.V;
  for (int i = n; i < 2 * n; ++i) to(i, 2) -= 0.02 * std::clamp((from.V(i, 0) - 0.05) / 0.1, 0.0, 1.0);
  ASSERT_GT(gp::countSelfIntersections(to, from.F), 0);
  gp::LayeredGradingConfig config;
  config.smoothing_iterations = 0;
  const gp::MatrixX3dR X = gp::gradeWithoutCrossing(from.V, to, from.F, config);
  EXPECT_EQ(gp::countSelfIntersections(X, from.F), 0);
  for (int i = n; i < 2 * n; ++i) {
    // Above the lower sheet (which it pushed down by as much as it was held up) by the thickness, within the
    // projection's tolerance.
    EXPECT_GT(X(i, 2) - X(i - n, 2), 0.0029) << "vertex " << i;
    if (from.V(i, 0) < 0.04) EXPECT_EQ(X.row(i), to.row(i)) << "vertex " << i;
  }
}

TEST(LayeredGrading, NothingMovedIsNothingChangedAndBadInputIsRefused) {
  const gp::TriangleMesh from = twoSheets();
  EXPECT_TRUE(gp::gradeWithoutCrossing(from.V, from.V, from.F) == from.V);
  // A uniform move keeps the layers' gap: nothing is projected, and the smoothing leaves a uniform field.
  const gp::MatrixX3dR shifted = from.V.rowwise() + Eigen::RowVector3d(0.01, -0.02, 0.03);
  EXPECT_LT((gp::gradeWithoutCrossing(from.V, shifted, from.F) - shifted).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_THROW(gp::gradeWithoutCrossing(from.V, from.V.topRows(5), from.F), gp::InputError);
  gp::MatrixX3dR nan = from.V;
  nan(3, 1) = std::nan("");
  EXPECT_THROW(gp::gradeWithoutCrossing(from.V, nan, from.F), gp::InputError);
  gp::LayeredGradingConfig bad;
  bad.steps = 0;
  EXPECT_THROW(gp::gradeWithoutCrossing(from.V, shifted, from.F, bad), gp::InputError);
}

TEST(ClothScene, GradedTrousersDoNotCrossThemselvesOnNarrowerHips) {
  // The trousers' legs touch at the midline down to the knees; the plan's shape 0 brings its legs 3 cm closer. Graded
  // vertex by vertex the two legs' inner sides pass through each other and the crotch folds (218 self-intersecting
  // face pairs, 76 faces turned over): the rest garment must come out as the template does, free of crossings.
  gp::SceneConfig c = gp::loadScene(gp_test::sourcePath("config/scenes/trousers.yaml"), gp_test::sourcePath(""));
  c.betas = gp::datasetBodyShape(0);
  c.motion = "procedural:walk";
  const gp::ClothScene scene(c);
  EXPECT_EQ(gp::countSelfIntersections(scene.restMesh().V, scene.restMesh().F), 0);
}

}  // namespace

namespace {

/// The mannequin with its arms lowered to its sides by `angle` from the T-pose (pi/2: straight down).
gp::SmplPose armsLowered(double angle) {
  gp::SmplPose p;
  p.pose_rad.segment<3>(3 * 16) = Eigen::Vector3d(0, 0, -angle);  // left arm (+x) down
  p.pose_rad.segment<3>(3 * 17) = Eigen::Vector3d(0, 0, angle);   // right arm (-x) down
  return p;
}

TEST(ArmClearance, OpensArmsThatSinkIntoTheTrunkByTheLeastAngle) {
  gp::SmplBody body(gp_test::mannequin());
  const gp::SmplPose down = armsLowered(M_PI / 2);
  // Straight down, the mannequin's arms are inside its torso; the T-pose's are far from it.
  EXPECT_LT(gp::armTrunkGap(body, down, 0, 0.012), -0.01);
  EXPECT_LT(gp::armTrunkGap(body, down, 1, 0.012), -0.01);
  gp::ArmClearanceConfig c;
  std::array<double, 2> opened{};
  const gp::SmplPose out = gp::separateArms(body, down, c, &opened);
  for (int side = 0; side < 2; ++side) {
    const double gap = gp::armTrunkGap(body, out, side, c.clearance_m);
    EXPECT_GE(gap, c.clearance_m);
    EXPECT_LT(gap, c.clearance_m + 1e-3);  // the least angle: not opened past the clearance
    EXPECT_GT(opened[side], 0.05);
  }
  EXPECT_NEAR(opened[0], opened[1], 1e-6);  // the mannequin is symmetric
  // Only the shoulders change.
  for (int j = 0; j < gp::kNumJoints; ++j) {
    if (j == 16 || j == 17) continue;
    EXPECT_EQ(out.pose_rad.segment<3>(3 * j), down.pose_rad.segment<3>(3 * j)) << "joint " << j;
  }
  // Poses already clear are left alone, and so is a body without primitives.
  const gp::SmplPose tpose;
  const gp::SmplPose same = gp::separateArms(body, tpose, c, &opened);
  EXPECT_EQ(same.pose_rad, tpose.pose_rad);
  EXPECT_EQ(opened[0], 0.0);
  // The same pose always gives the same body (the scene's truth and the model's input agree).
  EXPECT_EQ(gp::separateArms(body, down, c).pose_rad, out.pose_rad);
}

TEST(LegClearance, OpensLegsThatCloseOnEachOtherByTheLeastAngleOnBothHips) {
  // The hips turned inward (left leg toward -x, right toward +x) by 0.2 rad cross the knees; opened, both hips
  // turn back by one angle, the least that keeps the gap (fails if one hip alone is opened, the gap is taken
  // between samples already touching at rest, or the angle overshoots).
  gp::SmplBody body(gp_test::mannequin());
  gp::SmplPose closed;
  closed.pose_rad.segment<3>(3 * 1) = Eigen::Vector3d(0, 0, -0.2);
  closed.pose_rad.segment<3>(3 * 2) = Eigen::Vector3d(0, 0, 0.2);
  gp::LegClearanceConfig c;
  c.clearance_m = 0.015;
  EXPECT_LT(gp::legGap(body, closed, c.clearance_m), 0.0);
  double opened = 0.0;
  const gp::SmplPose out = gp::separateLegs(body, closed, c, &opened);
  const double gap = gp::legGap(body, out, c.clearance_m);
  EXPECT_GE(gap, c.clearance_m);
  EXPECT_LT(gap, c.clearance_m + 1e-3);
  EXPECT_GT(opened, 0.05);
  EXPECT_LT(opened, 0.2 + 0.05);
  // Both hips by the same angle: the pose stays symmetric.
  EXPECT_NEAR(out.pose_rad[3 * 1 + 2], -out.pose_rad[3 * 2 + 2], 1e-9);
  for (int j = 0; j < gp::kNumJoints; ++j) {
    if (j == 1 || j == 2) continue;
    EXPECT_EQ(out.pose_rad.segment<3>(3 * j), closed.pose_rad.segment<3>(3 * j)) << "joint " << j;
  }
  const gp::SmplPose rest;
  EXPECT_EQ(gp::separateLegs(body, rest, c, &opened).pose_rad, rest.pose_rad) << "the rest pose is clear";
  EXPECT_EQ(opened, 0.0);
}

TEST(LimbOpener, OpensAsTheScenesTruthDoesWithoutAllocating) {
  // What a live predictor opens each pose with (a model's limbs) against what the scene's truth opens its motion
  // with (separateArms, then separateLegs): the same pose to the bit, on a shaped body, arms lowered into the torso
  // and hips closed; and without a heap allocation a pose (it runs every frame of garment_node).
  gp::SmplBody body(gp_test::mannequin());
  body.setShape(gp::datasetBodyShape(0));
  const gp::LimbClearance limbs{0.012, 0.015};
  const gp::LimbOpener opener(body, limbs);
  for (const double angle : {1.2, M_PI / 2}) {
    gp::SmplPose p = armsLowered(angle);
    p.pose_rad.segment<3>(3 * 1) = Eigen::Vector3d(0, 0, -0.15);
    p.pose_rad.segment<3>(3 * 2) = Eigen::Vector3d(0, 0, 0.15);
    gp::ArmClearanceConfig arms;
    arms.clearance_m = limbs.arm_m;
    gp::LegClearanceConfig legs;
    legs.clearance_m = limbs.leg_m;
    const gp::SmplPose truth = gp::separateLegs(body, gp::separateArms(body, p, arms), legs);
    ASSERT_GT((truth.pose_rad - p.pose_rad).cwiseAbs().maxCoeff(), 0.05) << "nothing to open";
    gp::SmplPose out;
    EXPECT_EQ(gp::tools::allocationsOf([&] { out = opener.open(p); }), 0);
    EXPECT_EQ(out.pose_rad, truth.pose_rad);
    EXPECT_EQ(gp::openLimbs(body, p, limbs).pose_rad, truth.pose_rad);
  }
  EXPECT_THROW(gp::LimbOpener(body, {-0.01, 0.0}), gp::InputError);
}

}  // namespace

namespace {

/// A 20 x 20 sheet (15 cm, stretch_compliance 2e-4 as cotton's preset) lying on the ground, and a second one laid
/// 1 cm above it: the second falls onto the first.
struct TwoSheets {
  gp::TriangleMesh mesh;
  int n = 0;  ///< vertices per sheet
  gp::SolverConfig config;
  gp::ClothMaterial material;

  TwoSheets() {
    material.stretch_compliance = 2e-4;
    const gp::TriangleMesh sheet = gp::makeGrid(20, 20, 0.15, 0.15, Eigen::Vector3d(-0.075, material.thickness_m, -0.075),
                                                Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
    mesh = twoLayers(sheet, Eigen::Vector3d(0.0, 0.01, 0.0));
    n = static_cast<int>(sheet.V.rows());
    config.method = gp::SolverMethod::kVbd;
    config.substeps = 4;
    config.stretch_iterations = 10;
    config.air_density_kg_m3 = 0.0;
    config.adapt_threads = false;
  }
  std::unique_ptr<gp::ClothSolver> solver(bool self_collision, int threads) const {
    gp::SolverConfig c = config;
    c.vbd.self_collision = self_collision;
    c.threads = threads;
    auto s = std::make_unique<gp::ClothSolver>(mesh, material, c);
    s->setPlanes({gp::PlaneCollider()});
    return s;
  }
};

}  // namespace

TEST(VbdSelfCollision, ASheetFallingOntoAnotherRestsOnItAtTheThickness) {
  // Half a second of the sheet falling onto the one on the ground. With self-collision it lies on it, no face of
  // one crossing the other, its middle about the thickness above; without (or with the penalty's sign wrong, or
  // pairs never pressed) it falls through onto the ground, where the other is.
  const TwoSheets scene;
  const int middle = 10 * 20 + 10;
  for (const bool self : {true, false}) {
    auto solver = scene.solver(self, 2);
    for (int f = 0; f < 15; ++f) solver->step();
    const gp::MatrixX3dR& X = solver->positions();
    ASSERT_TRUE(X.allFinite());
    const double gap_m = X(scene.n + middle, 1) - X(middle, 1);
    if (self) {
      EXPECT_EQ(gp::countSelfIntersections(X, scene.mesh.F), 0);
      EXPECT_GT(gap_m, 0.5 * solver->config().vbd.self_thickness_m);
      EXPECT_LT(gap_m, 2.0 * solver->config().vbd.self_thickness_m);
      EXPECT_GT(solver->lastStats().num_self_pressed, 0);
      EXPECT_GE(solver->lastStats().num_self_pairs, solver->lastStats().num_self_pressed);
    } else {
      EXPECT_LT(std::abs(gap_m), 0.5 * solver->config().vbd.self_thickness_m);
      EXPECT_EQ(solver->lastStats().num_self_pairs, 0);
    }
  }
}

TEST(VbdSelfCollision, DoesNotDependOnTheThreads) {
  // The sweeps read a pair's other vertices of the same colour where the iteration started: a sweep that read
  // them where another thread had just moved them would differ between runs and thread counts.
  const TwoSheets scene;
  auto one = scene.solver(true, 1), two = scene.solver(true, 2);
  for (int f = 0; f < 10; ++f) one->step(), two->step();
  EXPECT_GT(one->lastStats().num_self_pressed, 0);
  EXPECT_TRUE(one->positions() == two->positions());
}

TEST(ClothScene, StartNoiseMovesTheStartNotTheRestAndRepeatsPerSeed) {
  // The truth's floor (gp bench truth) starts the same run from a garment moved by micrometres: every vertex at most
  // that far from the rest garment, the rest state (what strain is measured against) untouched, the same noise for
  // the same seed and another for another seed; the scene file keeps it, so a rerun from the file repeats it.
  gp::SceneConfig c = broadBodyScene(true);
  c.start_noise_m = 10e-6;
  c.start_noise_seed = 1;
  const gp::ClothScene a(c), again(c);
  gp::SceneConfig other = c;
  other.start_noise_seed = 2;
  const gp::ClothScene b(other);
  const Eigen::VectorXd moved = (a.solver().positions() - a.restMesh().V).rowwise().norm();
  EXPECT_LE(moved.maxCoeff(), 10e-6 * (1 + 1e-9));
  EXPECT_GT(moved.minCoeff(), 0.0);
  EXPECT_GT(moved.mean(), 3e-6);
  EXPECT_EQ(a.restMesh().V, b.restMesh().V);
  EXPECT_TRUE(a.solver().positions() == again.solver().positions());
  EXPECT_FALSE(a.solver().positions() == b.solver().positions());
  const std::string path = gp_test::tmpPath("start_noise.yaml");
  std::ofstream(path) << gp::sceneToYaml(c);
  const gp::SceneConfig reread = gp::loadScene(path, "/nonexistent");
  EXPECT_EQ(reread.start_noise_m, c.start_noise_m);
  EXPECT_EQ(reread.start_noise_seed, c.start_noise_seed);
  EXPECT_EQ(gp::preRollFrames(c), 45);  // 1 s ramp and 0.5 s hold at 30 Hz
}
