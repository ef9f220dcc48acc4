// The cloth's contact with its colliders (contact_planes.h).

#include "contact_planes.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gp {

bool sphereContact(const ClothState& state, const SphereCollider& s, const Eigen::Vector3d& x, double u, double& d,
                   Eigen::Vector3d& n, Eigen::Vector3d& m) {
  const Eigen::Vector3d r = x - (s.center_m + u * state.config.frame_dt_s * s.velocity_m_s);
  const double len = r.norm();
  if (len < 1e-12) return false;
  d = len - s.radius_m;
  n = r / len;
  m = (state.config.frame_dt_s / state.config.substeps) * s.velocity_m_s;
  return true;
}

double contactProjection(const ClothState& state, int i, const Eigen::Vector3d& x, double u, Eigen::Vector3d& p,
                         Eigen::Vector3d& normal, Eigen::Vector3d& motion) {
  // Every collider in turn, as the XPBD response does; a pinched vertex is always held.
  const double thickness = state.material.thickness_m;
  double nearest = std::numeric_limits<double>::infinity();
  p = x;
  auto push = [&](double d, const Eigen::Vector3d& n, const Eigen::Vector3d& m) {
    if (d < nearest) {
      nearest = d;
      normal = n;
      motion = m;
    }
    if (d < thickness) p += (thickness - d) * n;
  };
  for (const PlaneCollider& pl : state.planes) push(pl.normal.dot(p) - pl.offset_m, pl.normal, Eigen::Vector3d::Zero());
  for (const SphereCollider& s : state.spheres) {
    double d;
    Eigen::Vector3d n, m;
    if (sphereContact(state, s, p, u, d, n, m)) push(d, n, m);
  }
  BodyContact contact;
  if (state.body && state.body->query(i, p, contact)) {
    if (contact.pinched) {
      p -= contact.distance_m * contact.normal;  // onto the mid-surface between the two parts
      nearest = -std::numeric_limits<double>::infinity();
      normal = contact.normal;
      motion = contact.surface_motion_m;
    } else {
      push(contact.distance_m, contact.normal, contact.surface_motion_m);
    }
  }
  return nearest;
}

bool nearestSurface(const ClothState& state, int i, const Eigen::Vector3d& x, double u, double& d, Eigen::Vector3d& n,
                    Eigen::Vector3d& m, double& o) {
  d = std::numeric_limits<double>::infinity();
  auto add = [&](double dist, const Eigen::Vector3d& normal, const Eigen::Vector3d& motion) {
    if (dist < d) d = dist, n = normal, m = motion, o = normal.dot(x) - dist;
  };
  for (const PlaneCollider& pl : state.planes) add(pl.normal.dot(x) - pl.offset_m, pl.normal, Eigen::Vector3d::Zero());
  for (const SphereCollider& s : state.spheres) {
    double dist;
    Eigen::Vector3d normal, motion;
    if (sphereContact(state, s, x, u, dist, normal, motion)) add(dist, normal, motion);
  }
  if (state.body) {
    std::array<BodyContact, BodyCollider::kMaxParts> parts;
    const int found = state.body->queryParts(i, x, parts);
    for (int k = 0; k < found; ++k) add(parts[k].distance_m, parts[k].normal, parts[k].surface_motion_m);
  }
  return std::isfinite(d);
}

void initContactPlanes(const ClothState& state, double k_edge, double contact_stiffness_n_m, ContactPlanes& planes) {
  const int n = static_cast<int>(state.X.rows());
  planes.normal.setZero(n, 3);
  planes.motion.setZero(n, 3);
  planes.offset.assign(n, 0.0);
  planes.stiffness.assign(n, 0.0);
  planes.normal_force.assign(n, 0.0);
  for (const ClothEdge& e : state.edges) planes.stiffness[e.a] += k_edge, planes.stiffness[e.b] += k_edge;
  for (double& k : planes.stiffness) k = std::max(k, contact_stiffness_n_m);
  planes.active.assign(n, 0);
  planes.held.assign(n, 0);
}

void selectContactPlanes(ClothState& state, const std::vector<int>& vertices, bool hold_pinched, double u,
                         ContactPlanes& planes) {
  // Contact planes where each vertex starts the substep or where inertia takes it (the nearer, or the start's if it
  // is inside a part), linearised once, as the penalty's set is. Each body part is a surface of its own. Cloth
  // between two is held where it is with hold_pinched (moved with the parts; the torn edges near closing arms went
  // from 1,132 % to 192 %), never on their mid-surface as XPBD holds it (a shirt tore, 48 % mean strain over 60
  // frames); against both surfaces at once it was squeezed out faster (README).
  const int rows = static_cast<int>(vertices.size());
  const double reach = state.material.thickness_m + kContactReachM;
  MatrixX3dR& P = state.P;
  const MatrixX3dR& X = state.X;
#pragma omp parallel for schedule(static) num_threads(state.threads)
  for (int r = 0; r < rows; ++r) {
    const int i = vertices[r];
    BodyContact pinch;
    planes.held[i] = hold_pinched && (planes.release.empty() || !planes.release[i]) && state.body &&
                     state.body->query(i, X.row(i).transpose(), pinch) && pinch.pinched;
    if (planes.held[i]) {
      planes.active[i] = 0;
      P.row(i) = X.row(i) + pinch.surface_motion_m.transpose();
      continue;
    }
    Eigen::Vector3d n, m, n2, m2;
    double d, o, d2, o2;
    nearestSurface(state, i, P.row(i).transpose(), u, d, n, m, o);  // d = inf if there is none
    // A vertex that starts inside a part leaves it by its start's nearest surface: past the part's axis the
    // prediction's is the far one. A vertex released 27 mm inside a forearm, carried on by the velocity of its held
    // move, left by the far side and tore its edges to 750 % (CMU 01_01, long sleeves, frame 141).
    if (nearestSurface(state, i, X.row(i).transpose(), u, d2, n2, m2, o2) && (d2 < d || d2 < 0.0)) {
      d = d2, n = n2, m = m2, o = o2;
    }
    planes.active[i] = d < reach;
    if (planes.active[i]) {
      planes.normal.row(i) = n.transpose();
      planes.motion.row(i) = m.transpose();
      planes.offset[i] = o;
    }
  }
}

void recordNormalForces(const ClothState& state, const std::vector<int>& vertices, ContactPlanes& planes) {
  const double thickness = state.material.thickness_m;
  for (const int i : vertices) {
    const double depth = thickness - (planes.normal.row(i).dot(state.P.row(i)) - planes.offset[i]);
    planes.normal_force[i] = planes.active[i] && depth > 0.0 ? planes.stiffness[i] * depth : 0.0;
  }
}

void pushOutLateContacts(ClothState& state, const std::vector<int>& vertices, const std::vector<char>* held,
                         const std::vector<char>& in_contact, double h, double u) {
  const int rows = static_cast<int>(vertices.size());
  const double max_correction = kMaxCorrectionSpeed * h;
  MatrixX3dR& P = state.P;
  int late = 0;
#pragma omp parallel for schedule(static) num_threads(state.threads) reduction(+ : late)
  for (int r = 0; r < rows; ++r) {
    const int i = vertices[r];
    if (held && (*held)[i]) continue;
    Eigen::Vector3d p, n, m;
    const Eigen::Vector3d x = P.row(i).transpose();
    const double d = contactProjection(state, i, x, u, p, n, m);
    if (d < 0.0 && std::isfinite(d)) {
      // Then out of whichever part it is still inside (kCreaseProjections). Without, 42 vertices of the long
      // sleeves on CMU 01_01 stayed more than 2 mm inside an arm or the torso after the push-out (README, "Creases").
      for (int k = 0; state.body && k < kCreaseProjections; ++k) {
        std::array<BodyContact, BodyCollider::kMaxParts> parts;
        const int found = state.body->queryParts(i, p, parts);
        const BodyContact* deepest = nullptr;
        for (int j = 0; j < found; ++j) {
          if (parts[j].distance_m < 0.0 && (!deepest || parts[j].distance_m < deepest->distance_m)) deepest = &parts[j];
        }
        if (!deepest) break;
        p -= deepest->distance_m * deepest->normal;
      }
      const Eigen::Vector3d push = p - x;
      const double len = push.norm();
      P.row(i) += (len > max_correction ? max_correction / len : 1.0) * push.transpose();
      if (!in_contact[i]) ++late;
    }
  }
  state.late_contacts += late;
}

}  // namespace gp
