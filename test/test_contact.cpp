// Contact robustness (issue 11's defects): degenerate triangles, creases, collapsed faces, stray vertices, and a
// body part that closes on cloth within one frame. Each test names the code it failed on before the fix.

#include <cmath>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/cloth_solver.h"
#include "garment_prediction/core/physics/mesh_collider.h"
#include "garment_prediction/core/physics/primitive_collider.h"
#include "garment_prediction/core/util/error.h"
#include "test_util.h"

namespace {

using gp::MatrixX3dR;
using gp::MatrixX3iR;

TEST(ClosestPoint, DegenerateTrianglesGiveTheNearestEdgePoint) {
  // Two coincident corners: Ericson's edge region divided 0 by 0 (NaN) here.
  const Eigen::Vector3d a(0, 0, 0), c(1, 0, 0), p(0.5, 1.0, 0.3);
  Eigen::Vector3d w = gp::closestPointBarycentric(p, a, a, c);
  ASSERT_TRUE(w.allFinite());
  EXPECT_NEAR(w.sum(), 1.0, 1e-15);
  EXPECT_GE(w.minCoeff(), 0.0);
  EXPECT_LT((w[0] * a + w[1] * a + w[2] * c - Eigen::Vector3d(0.5, 0, 0)).norm(), 1e-15);
  // All three corners in one point, and three collinear corners (closest point inside the longest edge).
  w = gp::closestPointBarycentric(p, a, a, a);
  ASSERT_TRUE(w.allFinite());
  EXPECT_NEAR(w.sum(), 1.0, 1e-15);
  const Eigen::Vector3d b(2, 0, 0);
  w = gp::closestPointBarycentric(Eigen::Vector3d(1.5, 1, 0), a, c, b);
  EXPECT_LT((w[0] * a + w[1] * c + w[2] * b - Eigen::Vector3d(1.5, 0, 0)).norm(), 1e-12);
  // A proper triangle is unchanged by the guard: the interior region.
  w = gp::closestPointBarycentric(Eigen::Vector3d(0.25, 0.25, 1.0), a, c, Eigen::Vector3d(0, 1, 0));
  EXPECT_LT((w - Eigen::Vector3d(0.5, 0.25, 0.25)).norm(), 1e-15);
}

/// A closed prism: the polygon (x, y; counter-clockwise, star-shaped about `centre`) extruded over z in [-1, 1],
/// faces oriented outward.
gp::TriangleMesh prism(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& centre) {
  const int n = static_cast<int>(polygon.size());
  gp::TriangleMesh m;
  m.V.resize(2 * n + 2, 3);
  for (int i = 0; i < n; ++i) {
    m.V.row(i) << polygon[i].x(), polygon[i].y(), -1.0;
    m.V.row(n + i) << polygon[i].x(), polygon[i].y(), 1.0;
  }
  m.V.row(2 * n) << centre.x(), centre.y(), -1.0;
  m.V.row(2 * n + 1) << centre.x(), centre.y(), 1.0;
  m.F.resize(4 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.F.row(4 * i) << i, j, n + j;           // side
    m.F.row(4 * i + 1) << i, n + j, n + i;
    m.F.row(4 * i + 2) << 2 * n, j, i;       // bottom cap, facing -z
    m.F.row(4 * i + 3) << 2 * n + 1, n + i, n + j;  // top cap, facing +z
  }
  return m;
}

bool insidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x()) {
      inside = !inside;
    }
  }
  return inside;
}

gp::SparseWeights rigidWeights(int rows) {
  gp::SparseWeights w;
  w.joint.setZero(rows, gp::kMaxInfluences);
  w.weight.setZero(rows, gp::kMaxInfluences);
  w.weight.col(0).setOnes();
  return w;
}

TEST(MeshBodyCollider, SignIsRightAtSharpAndConcaveCreases) {
  // A block with a V-notch (a concave crease at its bottom, 11 degrees wide) and a sharp convex rim on each side
  // of it. Points 1-8 mm from the notch's bottom edge and from the rims, in every direction in the xy-plane, and
  // 4 mm around two corners in every direction, against the prism's own inside test. With the single closest face's normal, points in an edge's Voronoi region tie
  // between the two faces and half of them took the wrong one's sign.
  const std::vector<Eigen::Vector2d> poly = {{-1, -1}, {1, -1}, {1, 1}, {0.1, 1}, {0, 0}, {-0.1, 1}, {-1, 1}};
  const gp::TriangleMesh m = prism(poly, Eigen::Vector2d(0, -0.5));
  gp::MeshBodyCollider collider(m, rigidWeights(static_cast<int>(m.V.rows())));
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  collider.setPose(pose);
  collider.setPose(pose);
  std::vector<Eigen::Vector3d> points;
  // Around corners (vertex pseudo-normals): the notch's bottom and a rim where they meet the caps.
  for (const Eigen::Vector3d& corner : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.1, 1, -1)}) {
    for (int k = 0; k < 200; ++k) {
      const double z = -1.0 + (2.0 * k + 1.0) / 200, t = 2.399963 * k;  // a Fibonacci sphere
      const double r = std::sqrt(1 - z * z);
      points.push_back(corner + 0.004 * Eigen::Vector3d(r * std::cos(t), r * std::sin(t), z));
    }
  }
  for (const Eigen::Vector2d& edge : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 1), Eigen::Vector2d(-0.1, 1)}) {
    for (double r : {0.001, 0.003, 0.008}) {
      for (int k = 0; k < 72; ++k) {
        const double t = 2 * M_PI * (k + 0.5) / 72;
        points.emplace_back(edge.x() + r * std::cos(t), edge.y() + r * std::sin(t), 0.3);
      }
    }
  }
  MatrixX3dR X(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) X.row(i) = points[i].transpose();
  collider.selectCandidates(X, 0.1);
  int wrong = 0, outside = 0;
  for (int i = 0; i < X.rows(); ++i) {
    gp::BodyContact c;
    ASSERT_TRUE(collider.query(i, X.row(i).transpose(), c)) << i;
    const bool in = std::abs(X(i, 2)) < 1.0 && insidePolygon(poly, X.row(i).head<2>().transpose());
    outside += in ? 0 : 1;
    if ((c.distance_m < 0) != in) ++wrong;
  }
  EXPECT_GT(outside, 100);  // both sides sampled
  EXPECT_EQ(wrong, 0) << "of " << X.rows();
}

TEST(MeshBodyCollider, FaceCollapsedBySkinningGivesNoNaN) {
  // A triangle whose corner is skinned onto another (as a real SMPL's closed elbow collapses faces): on a closed
  // body its neighbours tie with it, here it is the only face. Its coincident corners gave a NaN distance, and a
  // NaN correction of the cloth; now a contact is finite or there is none.
  gp::TriangleMesh tri;
  tri.V.resize(3, 3);
  tri.V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  tri.F.resize(1, 3);
  tri.F << 0, 1, 2;
  for (int moved = 0; moved < 3; ++moved) {  // each corner in turn onto the next one
    gp::SparseWeights weights = rigidWeights(3);
    weights.joint(moved, 0) = 1;
    gp::MeshBodyCollider collider(tri, weights);
    std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
    for (auto& T : pose) T.setIdentity();
    pose[1].translation() = (tri.V.row((moved + 1) % 3) - tri.V.row(moved)).transpose();
    collider.setPose(pose);
    collider.setPose(pose);
    MatrixX3dR X(4, 3);
    X << 0.3, 0.2, 0.1, 0.0, 0.0, 0.2, 1.2, 0.0, -0.1, -0.5, 0.5, 0.5;
    collider.selectCandidates(X, 2.0);
    for (int i = 0; i < X.rows(); ++i) {
      gp::BodyContact c;
      if (collider.query(i, X.row(i).transpose(), c)) {
        EXPECT_TRUE(std::isfinite(c.distance_m) && c.normal.allFinite() && c.surface_motion_m.allFinite())
            << "corner " << moved << " collapsed, point " << i;
      }
    }
  }
}

TEST(ClothSolver, AVertexInNoFaceIsRefusedByName) {
  // Its lumped mass was zero, its inverse mass infinite, and the cloth NaN within three steps.
  gp::TriangleMesh grid = gp::makeGrid(4, 4, 1.0, 1.0, Eigen::Vector3d(0, 2, 0), Eigen::Vector3d::UnitX(),
                                       -Eigen::Vector3d::UnitY());
  grid.V.conservativeResize(grid.V.rows() + 1, 3);
  grid.V.row(grid.V.rows() - 1) << 0.5, 1.5, 0.0;
  gp::ClothMaterial material;
  try {
    gp::ClothSolver solver(grid, material, gp::SolverConfig());
    ADD_FAILURE() << "accepted a vertex in no face";
  } catch (const gp::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 16 is in no face"), std::string::npos) << e.what();
  }
}

TEST(PrimitiveBodyCollider, PartsThatMeetOnlyInThePoseAreNotBlended) {
  // A torso and an arm 40 cm apart at rest, the arm lowered to 2 cm above the torso, blend radius 3.5 cm. The
  // smooth union over both webbed the gap: a point midway, 1 cm from each surface, read 1.25 mm, so cloth was held
  // off the body where an arm comes down on it (the body's mesh, made at rest, has no web). Parts joined at rest
  // (two cones of the torso) still blend, and queryParts gives the two parts as separate surfaces.
  const double blend = 0.035;
  const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
  gp::PrimitiveBodyCollider collider({torso, arm}, blend, 0.02);
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  pose[1].translation() = Eigen::Vector3d(0.0, -0.28, 0.0);  // arm axis at y = 0.12: surfaces 2 cm apart
  MatrixX3dR X(1, 3);
  X << 0.0, 0.06, 0.0;
  collider.setPose(pose);
  collider.setPose(pose);
  collider.selectCandidates(X, 0.2);
  gp::BodyContact c;
  ASSERT_TRUE(collider.query(0, X.row(0).transpose(), c));
  EXPECT_FALSE(c.pinched);
  EXPECT_NEAR(c.distance_m, 0.01, 1e-9);
  std::array<gp::BodyContact, gp::BodyCollider::kMaxParts> parts;
  ASSERT_EQ(collider.queryParts(0, X.row(0).transpose(), parts), 2);
  EXPECT_NEAR(parts[0].distance_m, 0.01, 1e-9);
  EXPECT_NEAR(parts[1].distance_m, 0.01, 1e-9);
  EXPECT_LT(parts[0].normal.dot(parts[1].normal), -0.99);  // facing each other
  // Joined at rest: a second torso cone 2 cm above the first, on the same joint. The blend between them stays
  // (the expression of unionDistance: min - h^2 blend / 4, h = (blend - |d1 - d2|) / blend).
  const gp::BodyPrimitive upper = gp_test::capsuleAlongX(0.12);
  gp::PrimitiveBodyCollider joined({torso, upper}, blend, 0.02);
  for (auto& T : pose) T.setIdentity();
  joined.setPose(pose);
  joined.setPose(pose);
  joined.selectCandidates(X, 0.2);
  ASSERT_TRUE(joined.query(0, X.row(0).transpose(), c));
  EXPECT_NEAR(c.distance_m, 0.01 - blend / 4, 1e-9);
  EXPECT_EQ(joined.queryParts(0, X.row(0).transpose(), parts), 1);
}

TEST(PrimitiveBodyCollider, APartClosingWithinTheFrameIsACandidate) {
  // An arm 40 cm above the torso at the frame's start comes down onto it by the frame's end, over a cloth point
  // just above the torso. Candidates chosen at the start only (within 20 cm) left the arm out: no pinch, and the
  // arm passed through the cloth unseen. With the frame's end pose the arm is a candidate and the point pinched.
  const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
  // Eight more parts around the point, 6-16 cm from it, all nearer than the arm at the start (the torso's stacked
  // cones): ranked by their distance at the start, they crowded the arm out of the candidates.
  std::vector<gp::BodyPrimitive> parts = {torso, arm};
  for (int k = 0; k < 8; ++k) {
    gp::BodyPrimitive p = gp_test::capsuleAlongX(0.0, 2);
    p.a_m.z() = p.b_m.z() = 0.10 + 0.015 * k;
    parts.push_back(p);
  }
  gp::PrimitiveBodyCollider collider(parts, 0.0, 0.02);
  std::array<Eigen::Isometry3d, gp::kNumJoints> start, end;
  for (auto& T : start) T.setIdentity();
  end = start;
  end[1].translation() = Eigen::Vector3d(0.0, -0.31, 0.0);  // arm axis at y = 0.09: it overlaps the torso by 1 cm
  MatrixX3dR X(1, 3);
  X << 0.0, 0.045, 0.0;
  collider.setPose(start);
  collider.setPose(start);
  collider.selectCandidates(X, 0.2, 1, &end);
  collider.setPose(end);
  gp::BodyContact c;
  ASSERT_TRUE(collider.query(0, X.row(0).transpose(), c));
  EXPECT_TRUE(c.pinched);
  EXPECT_NEAR(c.distance_m, 0.0, 1e-12);  // on the mid-surface between the two
  // Without the end pose the arm is no candidate (the old behaviour), so this is what the end pose buys.
  collider.setPose(start);
  collider.setPose(start);
  collider.selectCandidates(X, 0.2, 1);
  collider.setPose(end);
  ASSERT_TRUE(collider.query(0, X.row(0).transpose(), c));
  EXPECT_FALSE(c.pinched);
}

}  // namespace

namespace {

TEST(ClothSolver, StatisticsCountDeepVerticesAndStrainOutsidePinchedRegions) {
  // Issue 11's contact targets as the solver reports them: a vertex 5 mm inside a ball counts as deep, one 1 mm
  // inside only as inside; a vertex caught between two body parts is neither, and its stretched edges (100-124 %)
  // leave the worst strain outside the pinched region (41 %) to the free edges.
  MatrixX3dR corners(4, 3);
  corners << 0, 0, 0, 0.1, 0, 0, 0, 0, 0.1, 0.1, 0, 0.1;
  const gp::TriangleMesh rest = gp_test::quad(corners);
  gp::SolverConfig config;
  config.adapt_threads = false;
  gp::ClothSolver solver(rest, gp::ClothMaterial(), config);
  MatrixX3dR X(4, 3);
  X << 0, 0.045, 0, 0, 0.245, 0, 0, 0.245, 0.1, 0.1, 0.245, 0.1;
  solver.reset(X);
  const gp::BodyPrimitive torso = gp_test::capsuleAlongX(0.0), arm = gp_test::capsuleAlongX(0.40, 1);
  auto body = std::make_shared<gp::PrimitiveBodyCollider>(std::vector<gp::BodyPrimitive>{torso, arm}, 0.0, 0.02);
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  pose[1].translation() = Eigen::Vector3d(0.0, -0.31, 0.0);  // the arm pressed on the torso over vertex 0
  body->setPose(pose);
  body->setPose(pose);
  body->selectCandidates(X, 0.2);
  solver.setBody(body, [&](double) { return pose; });
  gp::SphereCollider deep, shallow;
  deep.center_m = Eigen::Vector3d(0.1, 0.29, 0.1);  // vertex 3 is 5 mm inside
  shallow.center_m = Eigen::Vector3d(0.0, 0.294, 0.1);  // vertex 2, 1 mm
  deep.radius_m = shallow.radius_m = 0.05;
  solver.setSpheres({deep, shallow});
  const gp::StepStats& s = solver.lastStats();
  EXPECT_EQ(s.num_pinched, 1);
  EXPECT_EQ(s.num_inside, 2);
  EXPECT_EQ(s.num_deep, 1);
  EXPECT_NEAR(s.max_stretch, std::sqrt(0.05) / 0.1 - 1.0, 1e-9);       // edge 0-2, at the pinched vertex
  EXPECT_NEAR(s.max_stretch_unheld, std::sqrt(2.0) - 1.0, 1e-9);        // edge 1-3, free
}

}  // namespace
