#include "garment_prediction/core/body/mannequin.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "garment_prediction/core/mesh/mesh_processing.h"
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
  const auto J = mannequinRestJoints();
  const std::vector<BodyPrimitive> prims = mannequinPrimitives();
  const ImplicitFunction sdf = [&](const Vec3& x) { return unionDistance(prims, x, config.blend_m); };

  // Mesh the implicit surface finely, then remesh to the target resolution.
  const double approx_area_m2 = 1.9;
  const double edge = edgeLengthForVertexCount(approx_area_m2, config.target_vertices);
  TriangleMesh surface = meshImplicitSurface(sdf, Vec3(0.0, 0.0, 0.01), 1.6, 0.6 * edge, 0.002);
  surface = remeshIsotropic(surface, edgeLengthForVertexCount(surfaceArea(surface), config.target_vertices), 5);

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
  const SparseWeights sparse = sparsifyWeights(m.weights);
  m.weights.setZero();
  for (int i = 0; i < V; ++i) {
    for (int k = 0; k < kMaxInfluences; ++k) m.weights(i, sparse.joint(i, k)) += sparse.weight(i, k);
  }

  // Joint regressor: for each joint, the affine combination of a band of nearby vertices closest to uniform
  // that reproduces the joint exactly (so regressed joints follow any affine change of the mesh exactly).
  m.j_regressor.setZero(kNumJoints, V);
  for (int j = 0; j < kNumJoints; ++j) {
    const Vec3 c = J.row(j).transpose();
    Eigen::VectorXd dist(V);
    for (int i = 0; i < V; ++i) dist[i] = (surface.V.row(i).transpose() - c).norm();
    const double nearest = dist.minCoeff();
    std::vector<int> band;
    for (double radius = 1.25 * nearest; band.size() < 16; radius *= 1.15) {
      band.clear();
      for (int i = 0; i < V; ++i) {
        if (dist[i] <= radius && (jointSide(j) == 0 || jointSide(j) * surface.V(i, 0) > 0)) band.push_back(i);
      }
    }
    const int n = static_cast<int>(band.size());
    Eigen::MatrixXd A(4, n);
    for (int k = 0; k < n; ++k) A.col(k) << surface.V.row(band[k]).transpose(), 1.0;
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(n, 1.0 / n);
    Eigen::Vector4d b;
    b << c, 1.0;
    const Eigen::VectorXd w = u + A.transpose() * (A * A.transpose()).ldlt().solve(b - A * u);
    for (int k = 0; k < n; ++k) m.j_regressor(j, band[k]) = w[k];
  }

  m.posedirs.setZero(3 * V, kPoseFeatureDim);
  m.parents = kSmplParents;
  validateBodyModel(m);
  return m;
}

}  // namespace gp
