// Contact with the body: the colliders' distances, candidates and pinches, on the template and shaped mannequin,
// and their robustness (issue 11's defects: degenerate triangles, creases, collapsed faces, stray vertices, a body
// part that closes on cloth within one frame; each of those tests names the code it failed on before the fix).

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/closest_point.h"
#include "garment_prediction/core/learn/dataset/garment_dataset.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/physics/cloth_scene.h"
#include "garment_prediction/core/physics/body_collider.h"
#include "garment_prediction/core/physics/body_projection.h"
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

TEST(PrimitiveBodyCollider, CapsuleDistanceAndPinchBetweenFacingParts) {
  // Two capsules along x (radius 5 cm), 30 cm apart at rest; posed 9 cm apart in y they overlap by 1 cm, like an
  // arm pressed on the torso.
  const gp::BodyPrimitive lower = gp_test::capsuleAlongX(0.0);
  gp::BodyPrimitive upper = gp_test::capsuleAlongX(0.30, 1);
  gp::PrimitiveBodyCollider collider({lower, upper}, 0.0, 0.02);
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  pose[1].translation() = Eigen::Vector3d(0.0, -0.21, 0.0);
  collider.setPose(pose);
  collider.setPose(pose);
  gp::MatrixX3dR X(4, 3);
  X << 0.0, -0.03, 0.0,   // inside the lower one only, far from the upper: plain contact
      0.0, 0.04, 0.0,     // inside both, below the mid-plane y = 0.045
      0.0, 0.0, 0.08,     // outside both, beside them
      0.0, 0.0, 0.5;      // far from both: no candidate
  collider.selectCandidates(X, 0.2);
  gp::BodyContact c;
  ASSERT_TRUE(collider.query(0, X.row(0).transpose(), c));
  EXPECT_FALSE(c.pinched);
  EXPECT_NEAR(c.distance_m, -0.02, 1e-12);
  EXPECT_NEAR(c.normal.y(), -1.0, 1e-12);
  ASSERT_TRUE(collider.query(1, X.row(1).transpose(), c));
  ASSERT_TRUE(c.pinched);
  // Moving by -distance along the normal lands on the mid-plane between the two surfaces.
  EXPECT_NEAR(X(1, 1) - c.distance_m * c.normal.y(), 0.045, 1e-12);
  ASSERT_TRUE(collider.query(2, X.row(2).transpose(), c));
  EXPECT_FALSE(c.pinched);
  EXPECT_GT(c.distance_m, 0.0);
  EXPECT_FALSE(collider.query(3, X.row(3).transpose(), c));

  // The same overlap built into the body (the two parts overlap at rest, like the torso's blend into the hips)
  // is no pinch: the point is pushed out of the union.
  upper.a_m.y() = upper.b_m.y() = 0.09;
  gp::PrimitiveBodyCollider blended({lower, upper}, 0.0, 0.02);
  pose[1].setIdentity();
  blended.setPose(pose);
  blended.setPose(pose);
  blended.selectCandidates(X, 0.2);
  ASSERT_TRUE(blended.query(1, X.row(1).transpose(), c));
  EXPECT_FALSE(c.pinched);
  EXPECT_LT(c.distance_m, 0.0);
}

TEST(PrimitiveBodyCollider, EveryPartWithinTheRadiusIsACandidateOfATaperedCone) {
  // One strongly tapered cone (1 cm to 12 cm over 40 cm), moved and turned by its joint. Candidates are culled by
  // each cone's bounding sphere before its distance is taken: every point within the radius of its surface must
  // still find it, at the cone's own distance, and every point beyond must not. Points just past the wide end,
  // along the axis and beside it, are what a sphere of the wrong size (the small end's radius, or no half length)
  // loses.
  gp::BodyPrimitive cone;
  cone.a_m = {-0.2, 0.0, 0.0};
  cone.b_m = {0.2, 0.0, 0.0};
  cone.ra_m = 0.01;
  cone.rb_m = 0.12;
  gp::PrimitiveBodyCollider collider({cone}, 0.01, 0.02);
  std::array<Eigen::Isometry3d, gp::kNumJoints> pose;
  for (auto& T : pose) T.setIdentity();
  pose[0] = Eigen::Translation3d(0.3, 1.1, -0.2) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  collider.setPose(pose);
  collider.setPose(pose);
  const Eigen::Vector3d a = pose[0] * cone.a_m, b = pose[0] * cone.b_m;
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d side = axis.unitOrthogonal();
  const double radius = 0.05;
  std::vector<Eigen::Vector3d> points = {b + (cone.rb_m + 0.03) * axis, b + (cone.rb_m + 0.045) * side,
                                         a - (cone.ra_m + 0.04) * axis, b + (cone.rb_m + 0.07) * axis};
  std::mt19937 rng(3);
  // Random points about the surface: along the axis and past both ends, at -2 to +9 cm from the local radius.
  std::uniform_real_distribution<double> along(-0.2, 1.2), turn(0.0, 2.0 * M_PI), offset(-0.02, 0.09);
  for (int k = 0; k < 400; ++k) {
    const double t = along(rng), r = cone.ra_m + std::clamp(t, 0.0, 1.0) * (cone.rb_m - cone.ra_m) + offset(rng);
    const Eigen::Vector3d dir = Eigen::AngleAxisd(turn(rng), axis) * side;
    points.push_back(a + t * (b - a) + r * dir);
  }
  gp::MatrixX3dR X(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) X.row(i) = points[i].transpose();
  collider.selectCandidates(X, radius);
  int near = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = gp::roundConeDistance(points[i], a, b, cone.ra_m, cone.rb_m);
    gp::BodyContact c;
    const bool found = collider.query(static_cast<int>(i), points[i], c);
    if (d <= radius - 1e-6) {
      ++near;
      ASSERT_TRUE(found) << "point " << i << " at " << d << " m from the cone found no candidate";
      EXPECT_NEAR(c.distance_m, d, 1e-12) << "point " << i;
    } else if (d > radius + 1e-6) {
      EXPECT_FALSE(found) << "point " << i << " at " << d << " m from the cone";
    }
  }
  EXPECT_GT(near, 150);  // most random points are within the radius, not only the placed ones
}

TEST(MeshBodyCollider, AgreesWithTheMannequinsAnalyticDistanceWhenPosed) {
  // The mannequin's mesh as a generic body mesh, against its own round cones, posed (moved and turned) so the
  // skinning path is exercised: points 1 cm outside and 5 mm inside the surface along the vertex normals.
  auto model = std::make_shared<gp::BodyModel>(gp::loadBodyModel(gp_test::sourcePath("models/mannequin.h5")));
  gp::SmplBody body(model);
  gp::MeshBodyCollider mesh({body.restVertices(), model->faces}, body.weights());
  gp::PrimitiveBodyCollider analytic(gp::shapedPrimitives(model->primitives, body.betas()),
                                     gp::MannequinConfig().blend_m);
  gp::SmplPose pose;
  pose.betas = body.betas();
  pose.trans_m = Eigen::Vector3d(0.5, 0.1, -0.2);
  pose.pose_rad.head<3>() = Eigen::Vector3d(0.0, 0.7, 0.0);
  const gp::Skeleton skeleton = body.skeleton(pose);
  gp::MatrixX3dR V;
  body.posedVertices(pose, skeleton, V);
  gp::MatrixX3dR N = gp::MatrixX3dR::Zero(V.rows(), 3);
  for (int f = 0; f < model->faces.rows(); ++f) {
    const Eigen::Vector3d a = V.row(model->faces(f, 0)), b = V.row(model->faces(f, 1)), c = V.row(model->faces(f, 2));
    for (int k = 0; k < 3; ++k) N.row(model->faces(f, k)) += (b - a).cross(c - a).transpose();
  }
  N.rowwise().normalize();
  gp::MatrixX3dR X(2 * V.rows(), 3);
  X.topRows(V.rows()) = V + 0.01 * N;
  X.bottomRows(V.rows()) = V - 0.005 * N;
  for (gp::BodyCollider* c : {static_cast<gp::BodyCollider*>(&mesh), static_cast<gp::BodyCollider*>(&analytic)}) {
    c->setPose(skeleton.skinning);
    c->setPose(skeleton.skinning);
    c->selectCandidates(X, 0.2);
  }
  int wrong_sign = 0, compared = 0;
  std::vector<double> diff;
  for (int i = 0; i < X.rows(); ++i) {
    gp::BodyContact m, a;
    ASSERT_TRUE(mesh.query(i, X.row(i).transpose(), m)) << "point " << i;
    if (!analytic.query(i, X.row(i).transpose(), a) || a.pinched) continue;
    ++compared;
    if ((m.distance_m < 0) != (i >= V.rows())) ++wrong_sign;
    diff.push_back(std::abs(m.distance_m - a.distance_m));
    EXPECT_LT(m.surface_motion_m.norm(), 1e-12);  // posed twice the same: the surface did not move
  }
  std::sort(diff.begin(), diff.end());
  // The README quotes this line. Measured: no wrong sign in 9,648 points; median 0.4 mm, 99th percentile 2.1 mm
  // (the mesh's chords and the blend against the exact surface).
  std::printf("mesh collider against the analytic mannequin: %d wrong signs in %d points, difference median %.1f mm, "
              "p99 %.1f mm\n", wrong_sign, compared, 1e3 * diff[diff.size() / 2], 1e3 * diff[diff.size() * 99 / 100]);
  EXPECT_EQ(wrong_sign, 0);
  EXPECT_LT(diff[diff.size() / 2], 0.001);
  EXPECT_THROW(gp::MeshBodyCollider({body.restVertices(), model->faces}, gp::SparseWeights()), gp::InputError);
}

TEST(BodyProjection, PushesVerticesInsideTheBodyOutToTheClearanceAndLeavesTheRest) {
  // A suit 15 mm outside the mannequin (its vertices along the mesh normals), posed with a turned, moved
  // root and a bent elbow; every other vertex put 8 mm inside instead. Projected, those are the clearance outside by
  // a collider of the test's own (not pinched ones); the others are where they were. Fails on a push along the
  // wrong side, a projection that moves vertices already clear, one that depends on the thread count, and a second
  // round that puts the vertices it pushes back in the wrong rows.
  auto model = std::make_shared<gp::BodyModel>(gp::loadBodyModel(gp_test::sourcePath("models/mannequin.h5")));
  gp::SmplBody body(model);
  const auto normalsOf = [&](const gp::MatrixX3dR& V) {
    gp::MatrixX3dR N = gp::MatrixX3dR::Zero(V.rows(), 3);
    for (int f = 0; f < model->faces.rows(); ++f) {
      const Eigen::Vector3d a = V.row(model->faces(f, 0)), b = V.row(model->faces(f, 1)), c = V.row(model->faces(f, 2));
      for (int k = 0; k < 3; ++k) N.row(model->faces(f, k)) += (b - a).cross(c - a).transpose();
    }
    N.rowwise().normalize();
    return N;
  };
  const gp::BodyProjectionConfig config;  // 4 mm clearance
  gp::BodyProjection projection(body, config);
  gp::SmplPose pose;
  pose.betas = body.betas();
  pose.trans_m = Eigen::Vector3d(0.3, 0.1, -0.2);
  pose.pose_rad.head<3>() = Eigen::Vector3d(0.0, 0.7, 0.0);
  pose.pose_rad.segment<3>(3 * 18) = Eigen::Vector3d(0.0, -1.2, 0.0);  // left elbow
  const gp::Skeleton skeleton = body.skeleton(pose);
  gp::MatrixX3dR V;
  body.posedVertices(pose, skeleton, V);
  const gp::MatrixX3dR N = normalsOf(V);
  gp::MatrixX3fR G(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) G.row(i) = (V.row(i) + (i % 2 ? -0.008 : 0.015) * N.row(i)).cast<float>();
  gp::MatrixX3fR one = G, two = G;
  const int moved = projection.project(pose, one, 1);
  projection.project(pose, two, 2);
  EXPECT_TRUE(one == two);
  // What two whole rounds give (every vertex's parts chosen anew in the second): the projection's second round over
  // the vertices its first pushed must give the same.
  auto whole = gp::makeBodyCollider(body);
  whole->setPose(skeleton.skinning);
  whole->setPose(skeleton.skinning);
  gp::MatrixX3dR X = G.cast<double>();
  for (int round = 0; round < 2; ++round) {
    whole->selectCandidates(X, config.reach_m);
    for (int i = 0; i < X.rows(); ++i) {
      Eigen::Vector3d x = X.row(i).transpose();
      gp::BodyContact c;
      if (!whole->query(i, x, c) || c.pinched || c.distance_m >= config.clearance_m) continue;
      for (int it = 0; it < 4 && c.distance_m < config.clearance_m - 1e-5; ++it) {
        x += (config.clearance_m - c.distance_m) * c.normal;
        if (!whole->query(i, x, c) || c.pinched) break;
      }
      X.row(i) = x.transpose();
    }
  }
  EXPECT_TRUE(X.cast<float>() == one);
  gp::PrimitiveBodyCollider check(gp::shapedPrimitives(model->primitives, body.betas()), gp::MannequinConfig().blend_m);
  check.setPose(skeleton.skinning);
  check.setPose(skeleton.skinning);
  const gp::MatrixX3dR before = G.cast<double>(), after = one.cast<double>();
  int inside = 0, out = 0, clear = 0, kept = 0, changed = 0;
  check.selectCandidates(before, 0.2);
  std::vector<char> was_clear(V.rows(), 0);
  for (int i = 0; i < V.rows(); ++i) {
    gp::BodyContact c;
    was_clear[i] = check.query(i, before.row(i).transpose(), c) && !c.pinched && c.distance_m >= config.clearance_m;
    changed += (before.row(i) != after.row(i));
  }
  check.selectCandidates(after, 0.2);
  for (int i = 0; i < V.rows(); ++i) {
    gp::BodyContact c;
    if (!check.query(i, after.row(i).transpose(), c) || c.pinched) continue;
    if (i % 2) {
      ++inside;
      out += c.distance_m > config.clearance_m - 0.0005;
    }
    if (was_clear[i]) {
      ++clear;
      kept += before.row(i) == after.row(i);
    }
  }
  EXPECT_EQ(moved, changed);
  ASSERT_GT(inside, 2000);
  EXPECT_GT(out, 0.99 * inside) << out << " of " << inside;
  EXPECT_EQ(kept, clear);
  gp::BodyProjectionConfig bad;
  bad.reach_m = 0.0;
  EXPECT_THROW(gp::BodyProjection(body, bad), gp::InputError);
}

TEST(PrimitiveBodyCollider, SelectNearLeavesOutOnlyPointsAtLeastTheDistanceFromTheBody) {
  // Points scattered from 2 cm inside to 6 cm outside the mannequin's mesh, the arms lowered onto the torso (parts
  // apart at rest, pinches), the root turned. Every point selectNear keeps has the contacts selectCandidates gives;
  // every point it leaves out is not pinched and at least the distance away. Fails on a bound from the nearest part
  // alone (the torso's stacked cones blend nearer than any of them: such points left out), on one that forgets the
  // pinches, and on one that leaves nothing out (the projection then costs what it did); kept points' contacts and
  // parts are compared in full.
  auto model = std::make_shared<gp::BodyModel>(gp::loadBodyModel(gp_test::sourcePath("models/mannequin.h5")));
  gp::SmplBody body(model);
  gp::SmplPose pose;
  pose.pose_rad.head<3>() = Eigen::Vector3d(0.0, 0.5, 0.0);
  pose.pose_rad.segment<3>(3 * 16) = Eigen::Vector3d(0.0, 0.0, -1.3);  // left shoulder: the arm down
  pose.pose_rad.segment<3>(3 * 17) = Eigen::Vector3d(0.0, 0.0, 1.3);
  const gp::Skeleton skeleton = body.skeleton(pose);
  gp::MatrixX3dR V;
  body.posedVertices(pose, skeleton, V);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset(-0.02, 0.06);
  std::normal_distribution<double> direction;
  gp::MatrixX3dR X(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d u(direction(rng), direction(rng), direction(rng));
    X.row(i) = V.row(i) + offset(rng) * u.normalized().transpose();
  }
  gp::PrimitiveBodyCollider all(gp::shapedPrimitives(model->primitives, body.betas()), gp::MannequinConfig().blend_m);
  gp::PrimitiveBodyCollider near(gp::shapedPrimitives(model->primitives, body.betas()), gp::MannequinConfig().blend_m);
  for (gp::PrimitiveBodyCollider* c : {&all, &near}) {
    c->setPose(skeleton.skinning);
    c->setPose(skeleton.skinning);
  }
  all.selectCandidates(X, 0.05);
  for (const double within : {0.0, 0.004, 0.01}) {
    std::vector<char> kept;
    near.selectNear(X, 0.05, within, kept, 2);
    ASSERT_EQ(kept.size(), static_cast<size_t>(X.rows()));
    int left_out = 0, pinched = 0, nearer = 0, differ = 0;
    for (int i = 0; i < X.rows(); ++i) {
      const Eigen::Vector3d x = X.row(i).transpose();
      gp::BodyContact a, b;
      const bool has = all.query(i, x, a);
      pinched += has && a.pinched;
      if (!kept[i]) {
        ++left_out;
        nearer += near.query(i, x, b) || (has && (a.pinched || a.distance_m < within));
        continue;
      }
      differ += near.query(i, x, b) != has ||
                (has && (a.distance_m != b.distance_m || a.pinched != b.pinched || a.normal != b.normal));
      std::array<gp::BodyContact, gp::BodyCollider::kMaxParts> pa, pb;
      const int na = all.queryParts(i, x, pa);
      differ += near.queryParts(i, x, pb) != na || (na == 2 && pa[1].distance_m != pb[1].distance_m);
    }
    EXPECT_EQ(nearer, 0) << "points left out nearer than " << within << " or pinched";
    EXPECT_EQ(differ, 0) << "points kept whose contact differs";
    EXPECT_GT(pinched, 20);
    EXPECT_GT(left_out, X.rows() / 5) << "within " << within << ": " << pinched << " pinched";
    EXPECT_LT(left_out, X.rows()) << "within " << within;
  }
}

TEST(PrimitiveBodyCollider, TheShapedMeshLiesOnItsShapedPrimitives) {
  // The body rviz shows (the mannequin's mesh) and the body the cloth meets (its round cones), shaped alike: on the
  // template, the training plan's two shapes and every used beta at -1.5 and +1.5, few mesh vertices more than 4 mm
  // outside the shaped cones (where cloth on the cones would show the mesh through it) and no face turned over on
  // the plan's shapes. Fails on blend shapes that are not fitted to the cones (the positional and radial fields
  // alone: 336 vertices over 4 mm on shape 0, up to 13.7 mm at the head and shoulders), on an unsmoothed fit (19
  // faces turned over at the crotch on shape 0) and on a collider whose blend or candidate choice drifts from the
  // mesh's union.
  auto model = std::make_shared<gp::BodyModel>(gp::loadBodyModel(gp_test::sourcePath("models/mannequin.h5")));
  const gp::MatrixX3dR& T = model->v_template;
  auto faceNormal = [](const gp::MatrixX3dR& V, const Eigen::Vector3i& f) {
    const Eigen::Vector3d a = V.row(f[0]), b = V.row(f[1]), c = V.row(f[2]);
    return Eigen::Vector3d((b - a).cross(c - a));
  };
  auto check = [&](const gp::Betas& betas, const std::string& name, int max_over_4mm, int max_flipped) {
    gp::SmplBody body(model);
    body.setShape(betas);
    gp::SmplPose pose;
    pose.betas = betas;
    const gp::Skeleton skeleton = body.skeleton(pose);
    gp::MatrixX3dR V;
    body.posedVertices(pose, skeleton, V);
    gp::PrimitiveBodyCollider cones(gp::shapedPrimitives(model->primitives, betas), gp::MannequinConfig().blend_m);
    cones.setPose(skeleton.skinning);
    cones.selectCandidates(V, 0.05);
    double outside_m = 0.0, inside_m = 0.0;
    int over_4mm = 0;
    for (int i = 0; i < V.rows(); ++i) {
      gp::BodyContact c;
      ASSERT_TRUE(cones.query(i, V.row(i).transpose(), c)) << name << ", vertex " << i;
      outside_m = std::max(outside_m, c.distance_m);
      inside_m = std::max(inside_m, -c.distance_m);
      over_4mm += c.distance_m > 0.004;
    }
    int flipped = 0;
    for (int f = 0; f < model->faces.rows(); ++f) {
      const Eigen::Vector3i face = model->faces.row(f);
      flipped += faceNormal(V, face).dot(faceNormal(T, face)) <= 0.0;
    }
    std::printf("mannequin mesh on its cones, %s: %d vertices more than 4 mm outside, at most %.1f mm outside and "
                "%.1f mm inside, %d faces turned over\n", name.c_str(), over_4mm, 1e3 * outside_m, 1e3 * inside_m,
                flipped);
    EXPECT_LE(over_4mm, max_over_4mm) << name;
    EXPECT_LT(outside_m, 0.02) << name;
    EXPECT_LT(inside_m, 0.025) << name;
    EXPECT_LE(flipped, max_flipped) << name;
  };
  check(gp::Betas::Zero(), "template", 0, 0);
  check(gp::datasetBodyShape(0), "plan shape 0", 15, 0);
  check(gp::datasetBodyShape(1), "plan shape 1", 15, 0);
  for (int k = 0; k < 8; ++k) {
    for (const double beta : {-1.5, 1.5}) {
      gp::Betas b = gp::Betas::Zero();
      b[k] = beta;
      // At these extremes the thighs' overlap at the crotch moves too far for a linear blend shape.
      check(b, "beta" + std::to_string(k) + (beta < 0 ? " -1.5" : " +1.5"), 30, 12);
    }
  }
}

}  // namespace
