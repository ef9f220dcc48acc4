#include "garment_prediction/core/mesh/curvature.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace gp {

namespace {
constexpr double kMinFaceArea = 1e-18;  // [m^2]
}  // namespace

Eigen::VectorXd mixedVoronoiAreas(const MatrixX3dR& V, const MatrixX3iR& F) {
  Eigen::VectorXd area = Eigen::VectorXd::Zero(V.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const int idx[3] = {F(f, 0), F(f, 1), F(f, 2)};
    const Eigen::Vector3d p[3] = {V.row(idx[0]), V.row(idx[1]), V.row(idx[2])};
    const double face_area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (face_area < kMinFaceArea) continue;
    double cot[3];
    bool obtuse_at[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = p[(k + 1) % 3] - p[k], w = p[(k + 2) % 3] - p[k];
      cot[k] = u.dot(w) / u.cross(w).norm();
      obtuse_at[k] = u.dot(w) < 0.0;
    }
    const bool obtuse = obtuse_at[0] || obtuse_at[1] || obtuse_at[2];
    for (int k = 0; k < 3; ++k) {
      if (!obtuse) {
        // Voronoi area at corner k: the edges to the two other corners, weighted by the cotangents opposite them.
        const double e_next = (p[(k + 1) % 3] - p[k]).squaredNorm(), e_prev = (p[(k + 2) % 3] - p[k]).squaredNorm();
        area[idx[k]] += (e_next * cot[(k + 2) % 3] + e_prev * cot[(k + 1) % 3]) / 8.0;
      } else {
        area[idx[k]] += obtuse_at[k] ? face_area / 2.0 : face_area / 4.0;
      }
    }
  }
  return area;
}

Eigen::VectorXd gaussianCurvature(const MatrixX3dR& V, const MatrixX3iR& F, const MeshTopology& topology) {
  const int n = static_cast<int>(V.rows());
  Eigen::VectorXd angle_sum = Eigen::VectorXd::Zero(n);
  for (int f = 0; f < F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = V.row(F(f, k)), b = V.row(F(f, (k + 1) % 3)), c = V.row(F(f, (k + 2) % 3));
      const Eigen::Vector3d u = b - a, w = c - a;
      angle_sum[F(f, k)] += std::atan2(u.cross(w).norm(), u.dot(w));  // robust for slivers (atan2(0, 0) = 0)
    }
  }
  const Eigen::VectorXd area = mixedVoronoiAreas(V, F);
  const double floor = n > 0 ? kCrumpledAreaFraction * area.sum() / n : 0.0;
  Eigen::VectorXd K(n);
  for (int i = 0; i < n; ++i) {
    const double full = topology.border_vertex[i] ? M_PI : 2.0 * M_PI;
    K[i] = floor > 0.0 ? (full - angle_sum[i]) / std::max(area[i], floor) : 0.0;
  }
  return K;
}

Eigen::VectorXd rayleighQuotientCurvature(const MatrixX3dR& V, const MatrixX3iR& F, const MeshTopology& topology) {
  const int n = static_cast<int>(V.rows());
  Eigen::VectorXd rq(n);
  for (int i = 0; i < n; ++i) {
    const int begin = topology.ring_start[i], end = topology.ring_start[i + 1];
    const Eigen::Vector3d gi = V.row(i);
    Eigen::Vector3d mean = gi;
    for (int r = begin; r < end; ++r) mean += V.row(topology.ring[r]).transpose();
    const double m = 1.0 + (end - begin);
    mean /= m;
    Eigen::Matrix3d sigma = (gi - mean) * (gi - mean).transpose();
    for (int r = begin; r < end; ++r) {
      const Eigen::Vector3d d = V.row(topology.ring[r]).transpose() - mean;
      sigma += d * d.transpose();
    }
    sigma /= m;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    for (int k = topology.vertex_face_start[i]; k < topology.vertex_face_start[i + 1]; ++k) {
      const int f = topology.vertex_faces[k];
      const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
      normal += (b - a).cross(c - a);
    }
    if (!(normal.norm() > 1e-12 * std::max(sigma.trace(), 1e-300))) {
      normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(sigma).eigenvectors().col(0);
    }
    const auto quotient = [&sigma](const Eigen::Vector3d& x) {
      const double xx = x.squaredNorm();
      return xx > 0.0 ? x.dot(sigma * x) / xx : -1.0;  // -1: no direction
    };
    double lo = quotient(normal), hi = lo;
    for (int r = begin; r < end; ++r) {
      const double q = quotient(V.row(topology.ring[r]).transpose() - gi);
      if (q < 0.0) continue;
      lo = lo < 0.0 ? q : std::min(lo, q);
      hi = std::max(hi, q);
    }
    rq[i] = hi > 0.0 && lo >= 0.0 ? std::clamp(lo / hi, 0.0, 1.0) : 0.0;
  }
  return rq;
}

}  // namespace gp
