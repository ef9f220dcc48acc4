#include "garment_prediction/core/body/mannequin.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Dense>

#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/mesh/vertex_smoothing.h"
#include "garment_prediction/core/body/sparse_weights.h"

namespace gp {

namespace {

using Vec3 = Eigen::Vector3d;

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// +1 for joints on the body's left, -1 on the right, 0 on the midline (SMPL naming).
int jointSide(int joint) {
  const std::string& name = smplJointNames()[joint];
  if (name.rfind("left_", 0) == 0) return 1;
  if (name.rfind("right_", 0) == 0) return -1;
  return 0;
}

/// Landmarks the shape fields are defined against.
struct Landmarks {
  double floor_y, hip_y, pelvis_y, spine1_y, spine2_y, collar_y, neck_y, head_y, shoulder_x;
  Vec3 head;
};

Landmarks landmarks(const Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>& J) {
  Landmarks l;
  l.floor_y = -1.17;
  l.hip_y = J(1, 1);
  l.pelvis_y = J(0, 1);
  l.spine1_y = J(3, 1);
  l.spine2_y = J(6, 1);
  l.collar_y = J(13, 1);
  l.neck_y = J(12, 1);
  l.head_y = J(15, 1);
  l.shoulder_x = J(16, 0);
  l.head = J.row(15).transpose();
  return l;
}

/// Shape fields that depend on position only (betas 0, 3, 4, 5, 6, 7); see the header for their meaning.
Vec3 positionalShapeDir(const Landmarks& l, const Vec3& p, int k) {
  switch (k) {
    case 0:
      return 0.06 * (p - Vec3(0.0, l.floor_y, 0.0));
    case 3:
      return Vec3(0.0, 0.06 * (std::min(p.y(), l.hip_y) - l.floor_y), 0.0);
    case 4: {
      const double ax = std::abs(p.x());
      return ax > l.shoulder_x ? Vec3(0.06 * (p.x() - std::copysign(l.shoulder_x, p.x())), 0.0, 0.0) : Vec3::Zero();
    }
    case 5:
      return Vec3(0.03 * std::clamp(p.x() / l.shoulder_x, -1.0, 1.0) * smoothstep(l.spine2_y, l.collar_y, p.y()), 0.0, 0.0);
    case 6:
      return Vec3(0.02 * std::clamp(p.x() / 0.1, -1.0, 1.0) * (1.0 - smoothstep(l.pelvis_y, l.spine1_y, p.y())), 0.0, 0.0);
    case 7:
      return 0.08 * (p - l.head) * smoothstep(l.neck_y, l.head_y, p.y());
    default:
      return Vec3::Zero();
  }
}

Vec3 closestAxisPoint(const BodyPrimitive& q, const Vec3& p) {
  const Vec3 ab = q.b_m - q.a_m;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - q.a_m).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return q.a_m + t * ab;
}

bool isTorso(const BodyPrimitive& q) { return q.region == BodyRegion::kTorso || q.region == BodyRegion::kHips; }

/// Soft assignment of a surface point to primitives: exp(-(d/s)^2) on the distance outside each primitive,
/// with limbs of the other side excluded (the inner thighs are close but must not share weights).
Eigen::VectorXd primitiveAffinity(const std::vector<BodyPrimitive>& prims, const Vec3& p, double softness_m) {
  Eigen::VectorXd a(prims.size());
  for (size_t i = 0; i < prims.size(); ++i) {
    const BodyPrimitive& q = prims[i];
    const int side = jointSide(q.joint);
    if (side != 0 && side * p.x() < -0.01) {
      a[i] = 0.0;
      continue;
    }
    const double d = std::max(0.0, roundConeDistance(p, q.a_m, q.b_m, q.ra_m, q.rb_m));
    a[i] = std::exp(-(d / softness_m) * (d / softness_m));
  }
  const double sum = a.sum();
  if (sum > 0) a /= sum;
  return a;
}

Vec3 unionNormal(const std::vector<BodyPrimitive>& prims, double blend_m, const Vec3& p) {
  constexpr double kH = 1e-6;
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = kH;
    g[a] = unionDistance(prims, p + e, blend_m) - unionDistance(prims, p - e, blend_m);
  }
  return g.normalized();
}

/// Where the template's vertex v lands on the shaped primitives: the guess moved along v's normal n (the nearest
/// root, so a vertex never jumps to another part) until it is as far from the shaped surface as v is from the
/// template's, the mesh's own offset kept.
Vec3 ontoShapedSurface(const std::vector<BodyPrimitive>& shaped, double blend_m, double offset_m, const Vec3& guess,
                       const Vec3& n) {
  auto f = [&](double t) { return unionDistance(shaped, guess + t * n, blend_m) - offset_m; };
  const double f0 = f(0.0);
  if (f0 == 0.0) return guess;
  constexpr double kStep = 5e-4, kReach = 0.05;
  for (double t = kStep; t <= kReach; t += kStep) {
    for (const double sign : {1.0, -1.0}) {
      double lo = sign * (t - kStep), hi = sign * t;
      if ((f(hi) > 0) == (f0 > 0)) continue;
      double flo = f(lo);
      for (int it = 0; it < 40; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if ((fm > 0) == (flo > 0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      return guess + 0.5 * (lo + hi) * n;
    }
  }
  // In a crease (armpit, crotch) the normal can miss the moved surface: then the nearest point of it.
  Vec3 p = guess;
  for (int it = 0; it < 20; ++it) {
    const double d = unionDistance(shaped, p, blend_m) - offset_m;
    if (std::abs(d) < 1e-7) break;
    p -= d * unionNormal(shaped, blend_m, p);
  }
  return p;
}

/// Replaces each guessed blend shape (the positional and radial fields) by the least-squares line through the
/// guess put onto the primitives shaped by that beta alone at +-0.5, +-1 and +-1.5, so the shaped mesh stays on the
/// shaped cones over the range of shapes used, not only at one of them. The correction to the guess is smoothed
/// over two rings: in the creases (crotch, armpits) neighbours land on different parts, and unsmoothed their faces
/// turn over.
void fitShapeDirsToPrimitives(BodyModel& m, double blend_m) {
  const int V = static_cast<int>(m.v_template.rows());
  const std::array<double, 6> samples = {-1.5, -1.0, -0.5, 0.5, 1.0, 1.5};
  // Height, leg length and arm length move the cones by a piecewise affine map that the mesh's field already is;
  // girth, torso girth, shoulders, hips and head grow radii or bend space across a cone, and are fitted.
  for (const int k : {1, 2, 5, 6, 7}) {
    std::array<std::vector<BodyPrimitive>, samples.size()> shaped;
    for (size_t s = 0; s < samples.size(); ++s) {
      Eigen::Matrix<double, kNumBetas, 1> betas = Eigen::Matrix<double, kNumBetas, 1>::Zero();
      betas[k] = samples[s];
      shaped[s] = shapedPrimitives(m.primitives, betas);
    }
    MatrixX3dR correction(V, 3);
    for (int i = 0; i < V; ++i) {
      const Vec3 v = m.v_template.row(i).transpose();
      const Vec3 dir = m.shapedirs.block<3, 1>(3 * i, k);
      const double offset = unionDistance(m.primitives, v, blend_m);
      const Vec3 n = unionNormal(m.primitives, blend_m, v);
      Vec3 fit = Vec3::Zero();
      double norm = 0.0;
      for (size_t s = 0; s < samples.size(); ++s) {
        fit += samples[s] * (ontoShapedSurface(shaped[s], blend_m, offset, v + samples[s] * dir, n) - v);
        norm += samples[s] * samples[s];
      }
      correction.row(i) = (fit / norm - dir).transpose();
    }
    correction = smoothedOverEdges(correction, m.faces, 2);
    for (int i = 0; i < V; ++i) m.shapedirs.block<3, 1>(3 * i, k) += correction.row(i).transpose();
  }
}

/// For each joint, the affine combination of a band of nearby vertices closest to uniform that reproduces the joint
/// exactly and moves it with each shape coefficient exactly as the primitives' fields move it (so regressed joints
/// follow any affine change of the mesh, and the cones posed about them stay where their shape put them).
Eigen::MatrixXd jointRegressor(const BodyModel& m, const Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor>& J) {
  const int V = static_cast<int>(m.v_template.rows());
  const Landmarks l = landmarks(J);
  std::vector<int> betas;
  for (int k = 0; k < kNumBetas; ++k) {
    if (!m.shapedirs.col(k).isZero()) betas.push_back(k);
  }
  const int rows = 4 + 3 * static_cast<int>(betas.size());
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(kNumJoints, V);
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3 c = J.row(j).transpose();
    Eigen::VectorXd dist(V);
    for (int i = 0; i < V; ++i) dist[i] = (m.v_template.row(i).transpose() - c).norm();
    const double nearest = dist.minCoeff();
    std::vector<int> band;
    for (double radius = 1.25 * nearest; static_cast<int>(band.size()) < 2 * rows; radius *= 1.15) {
      band.clear();
      for (int i = 0; i < V; ++i) {
        if (dist[i] <= radius && (jointSide(j) == 0 || jointSide(j) * m.v_template(i, 0) > 0)) band.push_back(i);
      }
    }
    const int n = static_cast<int>(band.size());
    Eigen::MatrixXd A(rows, n);
    Eigen::VectorXd b(rows);
    b.head<4>() << c, 1.0;
    for (int k = 0; k < n; ++k) A.col(k).head<4>() << m.v_template.row(band[k]).transpose(), 1.0;
    for (size_t s = 0; s < betas.size(); ++s) {
      b.segment<3>(4 + 3 * s) = positionalShapeDir(l, c, betas[s]);
      for (int k = 0; k < n; ++k) A.col(k).segment<3>(4 + 3 * s) = m.shapedirs.block<3, 1>(3 * band[k], betas[s]);
    }
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 1.0 / n);
    const Eigen::VectorXd w = u + A.completeOrthogonalDecomposition().solve(b - A * u);
    for (int k = 0; k < n; ++k) R(j, band[k]) = w[k];
  }
  return R;
}

void addCone(std::vector<BodyPrimitive>& out, int joint, BodyRegion region, const Vec3& a, const Vec3& b, double ra,
             double rb) {
  BodyPrimitive q;
  q.joint = joint;
  q.region = region;
  q.a_m = a;
  q.b_m = b;
  q.ra_m = ra;
  q.rb_m = rb;
  out.push_back(q);
}

}  // namespace

Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor> mannequinRestJoints() {
  Eigen::Matrix<double, kNumJoints, 3, Eigen::RowMajor> J;
  // SMPL's T-pose layout (close to SMPL's neutral template), metres, y up, x to the body's left, z forward.
  J << 0.0, -0.22, 0.02,   // pelvis
      0.07, -0.31, 0.01,   // left_hip
      -0.07, -0.31, 0.01,  // right_hip
      0.0, -0.10, 0.0,     // spine1
      0.10, -0.69, 0.01,   // left_knee
      -0.10, -0.69, 0.01,  // right_knee
      0.0, 0.03, 0.02,     // spine2
      0.10, -1.09, -0.03,  // left_ankle
      -0.10, -1.09, -0.03, // right_ankle
      0.0, 0.09, 0.02,     // spine3
      0.12, -1.14, 0.09,   // left_foot
      -0.12, -1.14, 0.09,  // right_foot
      0.0, 0.29, -0.01,    // neck
      0.08, 0.20, 0.0,     // left_collar
      -0.08, 0.20, 0.0,    // right_collar
      0.0, 0.37, 0.03,     // head
      0.19, 0.23, -0.01,   // left_shoulder
      -0.19, 0.23, -0.01,  // right_shoulder
      0.45, 0.22, -0.03,   // left_elbow
      -0.45, 0.22, -0.03,  // right_elbow
      0.70, 0.22, -0.02,   // left_wrist
      -0.70, 0.22, -0.02,  // right_wrist
      0.79, 0.21, -0.02,   // left_hand
      -0.79, 0.21, -0.02;  // right_hand
  return J;
}

std::vector<BodyPrimitive> mannequinPrimitives() {
  const auto J = mannequinRestJoints();
  auto j = [&](int i) { return Vec3(J.row(i).transpose()); };
  std::vector<BodyPrimitive> p;
  // Torso: horizontal capsules stacked closely and blended give an elliptic cross-section without ridges.
  // Profile (height [m] -> half-width, radius [m]) from the hips to the chest, linearly interpolated.
  const std::array<std::array<double, 3>, 5> profile = {{{-0.25, 0.085, 0.105},
                                                         {-0.12, 0.06, 0.095},
                                                         {0.0, 0.07, 0.098},
                                                         {0.10, 0.085, 0.10},
                                                         {0.19, 0.08, 0.09}}};
  const std::array<int, 4> spine = {0, 3, 6, 9};
  constexpr int kLevels = 9;
  for (int k = 0; k < kLevels; ++k) {
    const double y = profile.front()[0] + (profile.back()[0] - profile.front()[0]) * k / (kLevels - 1);
    size_t s = 0;
    while (s + 2 < profile.size() && y > profile[s + 1][0]) ++s;
    const double u = std::clamp((y - profile[s][0]) / (profile[s + 1][0] - profile[s][0]), 0.0, 1.0);
    const double hw = (1 - u) * profile[s][1] + u * profile[s + 1][1];
    const double r = (1 - u) * profile[s][2] + u * profile[s + 1][2];
    int joint = spine[0];
    for (int jj : spine) {
      if (std::abs(J(jj, 1) - y) < std::abs(J(joint, 1) - y)) joint = jj;
    }
    const double z = 0.01 * (1.0 - u);
    addCone(p, joint, y < -0.18 ? BodyRegion::kHips : BodyRegion::kTorso, Vec3(-hw, y, z), Vec3(hw, y, z), r, r);
  }
  addCone(p, 13, BodyRegion::kTorso, Vec3(0.03, 0.22, -0.01), j(16), 0.065, 0.058);
  addCone(p, 14, BodyRegion::kTorso, Vec3(-0.03, 0.22, -0.01), j(17), 0.065, 0.058);
  // Neck and head.
  addCone(p, 12, BodyRegion::kNeck, j(12) - Vec3(0.0, 0.04, 0.0), j(15), 0.055, 0.05);
  addCone(p, 15, BodyRegion::kHead, j(15) + Vec3(0.0, 0.07, 0.01), j(15) + Vec3(0.0, 0.14, 0.0), 0.09, 0.085);
  for (int s = 0; s < 2; ++s) {
    const int o = s;  // 0: left joints, 1: right joints (SMPL pairs differ by one)
    const double sx = s == 0 ? 1.0 : -1.0;
    // Arms.
    addCone(p, 16 + o, BodyRegion::kUpperArm, j(16 + o), j(18 + o), 0.05, 0.04);
    addCone(p, 18 + o, BodyRegion::kForearm, j(18 + o), j(20 + o), 0.04, 0.03);
    addCone(p, 20 + o, BodyRegion::kHand, j(20 + o), j(22 + o), 0.03, 0.027);
    addCone(p, 22 + o, BodyRegion::kHand, j(22 + o), j(22 + o) + Vec3(sx * 0.07, -0.005, 0.0), 0.025, 0.018);
    // Legs.
    addCone(p, 1 + o, BodyRegion::kThigh, j(1 + o), j(4 + o), 0.085, 0.055);
    addCone(p, 4 + o, BodyRegion::kShin, j(4 + o), j(7 + o), 0.052, 0.038);
    addCone(p, 7 + o, BodyRegion::kFoot, j(7 + o) + Vec3(0.0, -0.04, -0.04), j(10 + o) + Vec3(0.0, -0.005, 0.0), 0.035,
            0.03);
    addCone(p, 10 + o, BodyRegion::kFoot, j(10 + o) + Vec3(0.0, -0.005, 0.0), j(10 + o) + Vec3(0.0, -0.01, 0.07), 0.03,
            0.024);
  }
  // Shape derivatives of the primitives, consistent with the vertex blend shapes.
  const Landmarks l = landmarks(J);
  for (BodyPrimitive& q : p) {
    for (int k = 0; k < kNumBetas; ++k) {
      q.shape_dirs.block<3, 1>(0, k) = positionalShapeDir(l, q.a_m, k);
      q.shape_dirs.block<3, 1>(3, k) = positionalShapeDir(l, q.b_m, k);
    }
    const double head = smoothstep(l.neck_y, l.head_y, 0.5 * (q.a_m.y() + q.b_m.y()));
    const std::array<double, kNumBetas> radius_gain = {0.06, 0.12, isTorso(q) ? 0.12 : 0.0, 0, 0, 0, 0, 0.08 * head, 0, 0};
    for (int k = 0; k < kNumBetas; ++k) {
      q.shape_dirs(6, k) = radius_gain[k] * q.ra_m;
      q.shape_dirs(7, k) = radius_gain[k] * q.rb_m;
    }
  }
  return p;
}

BodyModel buildMannequin(const MannequinConfig& config) {
  const std::vector<BodyPrimitive> prims = mannequinPrimitives();
  const ImplicitFunction sdf = [&](const Vec3& x) { return unionDistance(prims, x, config.blend_m); };

  // Mesh the implicit surface finely, then remesh to the target resolution.
  const double approx_area_m2 = 1.9;
  const double edge = edgeLengthForVertexCount(approx_area_m2, config.target_vertices);
  TriangleMesh surface = meshImplicitSurface(sdf, Vec3(0.0, 0.0, 0.01), 1.6, 0.6 * edge, 0.002);
  surface = remeshIsotropic(surface, edgeLengthForVertexCount(surfaceArea(surface), config.target_vertices), 5);
  return buildMannequinOn(surface, config);
}

BodyModel buildMannequinOn(const TriangleMesh& surface, const MannequinConfig& config) {
  const auto J = mannequinRestJoints();
  const std::vector<BodyPrimitive> prims = mannequinPrimitives();
  BodyModel m;
  m.v_template = surface.V;
  m.faces = surface.F;
  m.primitives = prims;
  const int V = static_cast<int>(surface.V.rows());

  // Skinning weights: primitive affinities summed per joint, then the 4 largest kept.
  m.weights.setZero(V, kNumJoints);
  const Landmarks l = landmarks(J);
  m.shapedirs.setZero(3 * V, kNumBetas);
  for (int i = 0; i < V; ++i) {
    const Vec3 v = surface.V.row(i).transpose();
    const Eigen::VectorXd a = primitiveAffinity(prims, v, config.skin_softness_m);
    Vec3 radial_all = Vec3::Zero();
    Vec3 radial_torso = Vec3::Zero();
    for (size_t k = 0; k < prims.size(); ++k) {
      m.weights(i, prims[k].joint) += a[k];
      const Vec3 r = v - closestAxisPoint(prims[k], v);
      radial_all += a[k] * r;
      if (isTorso(prims[k])) radial_torso += a[k] * r;
    }
    for (int k = 0; k < kNumBetas; ++k) m.shapedirs.block<3, 1>(3 * i, k) = positionalShapeDir(l, v, k);
    m.shapedirs.block<3, 1>(3 * i, 1) += 0.12 * radial_all;
    m.shapedirs.block<3, 1>(3 * i, 2) += 0.12 * radial_torso;
  }
  fitShapeDirsToPrimitives(m, config.blend_m);
  const SparseWeights sparse = sparsifyWeights(m.weights);
  m.weights.setZero();
  for (int i = 0; i < V; ++i) {
    for (int k = 0; k < kMaxInfluences; ++k) m.weights(i, sparse.joint(i, k)) += sparse.weight(i, k);
  }

  m.j_regressor = jointRegressor(m, J);

  m.posedirs.setZero(3 * V, kPoseFeatureDim);
  m.parents = kSmplParents;
  validateBodyModel(m);
  return m;
}

}  // namespace gp
