#include "garment_prediction/core/physics/primitive_collider.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gp {

namespace {
/// Round-cone distance in the primitive's rest frame and its gradient.
double coneDistance(const BodyPrimitive& q, const Eigen::Vector3d& p, Eigen::Vector3d& grad) {
  const Eigen::Vector3d ab = q.b_m - q.a_m;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - q.a_m).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d r = p - (q.a_m + t * ab);
  const double n = r.norm();
  grad = n > 1e-12 ? Eigen::Vector3d(r / n) : Eigen::Vector3d::UnitY();
  return n - (q.ra_m + t * (q.rb_m - q.ra_m));
}

/// A sphere holding the whole cone (centre, radius): no point of the cone is nearer to p than |p - centre| - radius,
/// so neither is its surface, which bounds coneDistance from below.
Eigen::Vector4d boundingSphere(const BodyPrimitive& q) {
  Eigen::Vector4d s;
  s.head<3>() = 0.5 * (q.a_m + q.b_m);
  s[3] = 0.5 * (q.b_m - q.a_m).norm() + std::max(q.ra_m, q.rb_m);
  return s;
}

/// p is so far beyond the sphere that distanceBound(sphere, p) > radius_m, told without a square root (the margin
/// of 1e-12 on the square is far over its rounding).
bool beyond(const Eigen::Vector4d& sphere, const Eigen::Vector3d& p, double radius_m) {
  const double reach = radius_m + sphere[3] + 1e-9;
  return (p - sphere.head<3>()).squaredNorm() > reach * reach * (1.0 + 1e-12);
}

double distanceBound(const Eigen::Vector4d& sphere, const Eigen::Vector3d& p) {
  // 1 nm below, so rounding never lets the bound pass a distance it should not.
  return (p - sphere.head<3>()).norm() - sphere[3] - 1e-9;
}

constexpr double kFacing = -0.5;  // surfaces face each other: normals more than 120 degrees apart
}  // namespace

PrimitiveBodyCollider::PrimitiveBodyCollider(std::vector<BodyPrimitive> primitives, double blend_m,
                                             double pinch_gap_m)
    : primitives_(std::move(primitives)), posed_(primitives_), blend_m_(blend_m), pinch_gap_m_(pinch_gap_m),
      bounds_(primitives_.size()), until_bounds_(primitives_.size()) {
  for (size_t k = 0; k < primitives_.size(); ++k) bounds_[k] = boundingSphere(primitives_[k]);
  for (auto& T : pose_) T.setIdentity();
  prev_pose_ = pose_;
  pose_inv_ = pose_;
}

void PrimitiveBodyCollider::setPose(const std::array<Eigen::Isometry3d, kNumJoints>& skinning) {
  prev_pose_ = pose_;
  pose_ = skinning;
  for (int j = 0; j < kNumJoints; ++j) pose_inv_[j] = pose_[j].inverse(Eigen::Isometry);
  // Rigid transforms keep distances: each cone is measured where it stands now, without moving every query
  // point back to the rest pose.
  for (size_t k = 0; k < primitives_.size(); ++k) {
    posed_[k] = primitives_[k];
    posed_[k].a_m = pose_[primitives_[k].joint] * primitives_[k].a_m;
    posed_[k].b_m = pose_[primitives_[k].joint] * primitives_[k].b_m;
    bounds_[k] = boundingSphere(posed_[k]);
  }
}

void PrimitiveBodyCollider::selectCandidates(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, int threads,
                                             const std::array<Eigen::Isometry3d, kNumJoints>* until) {
  if (candidates_.rows() < X.rows()) candidates_.resize(X.rows(), kMaxCandidates), apart_.resize(X.rows());
  selected_ = static_cast<int>(X.rows());
  if (until) {
    for (int j = 0; j < kNumJoints; ++j) until_inv_[j] = (*until)[j].inverse(Eigen::Isometry);
    until_ = primitives_;
    for (size_t k = 0; k < until_.size(); ++k) {
      BodyPrimitive& q = until_[k];
      q.a_m = (*until)[q.joint] * q.a_m;
      q.b_m = (*until)[q.joint] * q.b_m;
      until_bounds_[k] = boundingSphere(q);
    }
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int i = 0; i < X.rows(); ++i) {
    selectPoint(i, X.row(i).transpose(), radius_m, until != nullptr, std::numeric_limits<double>::infinity());
  }
}

void PrimitiveBodyCollider::selectNear(const Eigen::Ref<const MatrixX3dR>& X, double radius_m, double within_m,
                                       std::vector<char>& near, int threads) {
  if (candidates_.rows() < X.rows()) candidates_.resize(X.rows(), kMaxCandidates), apart_.resize(X.rows());
  selected_ = static_cast<int>(X.rows());
  near.resize(X.rows());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int i = 0; i < X.rows(); ++i) near[i] = selectPoint(i, X.row(i).transpose(), radius_m, false, within_m);
}

bool PrimitiveBodyCollider::selectPoint(int i, const Eigen::Vector3d& x, double radius_m, bool until,
                                        double within_m) {
  Eigen::Vector3d g;
  std::array<std::pair<double, int>, kMaxCandidates> best;
  best.fill({std::numeric_limits<double>::infinity(), -1});
  for (size_t k = 0; k < primitives_.size(); ++k) {
    // Most parts are far from the point: their bounding spheres rule them out without the cone's distance, and
    // a part ruled out would have failed the test below too (the bound is below the distance).
    // Squared first, with a margin over rounding, so the square root is taken only near the radius.
    if (beyond(bounds_[k], x, radius_m) && (!until || beyond(until_bounds_[k], x, radius_m))) continue;
    double bound = distanceBound(bounds_[k], x);
    if (until) bound = std::min(bound, distanceBound(until_bounds_[k], x));
    if (bound > radius_m || bound >= best.back().first) continue;
    double d = coneDistance(posed_[k], x, g);
    if (until) d = std::min(d, coneDistance(until_[k], x, g));
    if (d > radius_m || d >= best.back().first) continue;
    // Into the sorted list in place of its last (as sorting it would).
    const std::pair<double, int> entry{d, static_cast<int>(k)};
    int slot = kMaxCandidates - 1;
    for (; slot > 0 && entry < best[slot - 1]; --slot) best[slot] = best[slot - 1];
    best[slot] = entry;
  }
  if (std::isfinite(within_m) && best[0].second >= 0) {
    // smoothUnion's minimum over every candidate in its order; 1 nm below, as distanceBound.
    double d = best[0].first;
    for (int c = 1; c < kMaxCandidates && best[c].second >= 0; ++c) {
      const double h = blend_m_ > 0 ? std::max(blend_m_ - std::abs(d - best[c].first), 0.0) / blend_m_ : 0.0;
      d = std::min(d, best[c].first) - h * h * blend_m_ * 0.25;
    }
    if (d - 1e-9 >= within_m) best[0].second = -1;
  }
  for (int k = 0; k < kMaxCandidates; ++k) candidates_(i, k) = best[k].second;
  apart_[i] = 0;
  if (best[0].second < 0) return false;
  // Which candidates are apart at rest, once per frame (per query, at two cone distances a pair, it made the
  // shirt's XPBD step 1.7x slower): apart as posed at the frame's start or at its end (an arm that comes down
  // onto the torso during the frame is near the point only at the end, and only there tells the two apart).
  // x carried back to the rest pose by each candidate's joint, at the frame's start and at its end.
  std::array<Eigen::Vector3d, kMaxCandidates> rest, rest_until;
  int count = 0;
  for (; count < kMaxCandidates && best[count].second >= 0; ++count) {
    const int joint = primitives_[best[count].second].joint;
    rest[count] = pose_inv_[joint] * x;
    if (until) rest_until[count] = until_inv_[joint] * x;
  }
  uint64_t apart = 0;
  for (int a = 0; a < count; ++a) {
    for (int b = a + 1; b < count; ++b) {
      const int pa = best[a].second, pb = best[b].second;
      if (apartAtRest(pa, pb, rest[a], rest[b]) || (until && apartAtRest(pa, pb, rest_until[a], rest_until[b]))) {
        apart |= (uint64_t{1} << (a * kMaxCandidates + b)) | (uint64_t{1} << (b * kMaxCandidates + a));
      }
    }
  }
  apart_[i] = apart;
  return true;
}

bool PrimitiveBodyCollider::apartAtRest(int a, int b, const Eigen::Vector3d& x_a, const Eigen::Vector3d& x_b) const {
  // Carried back to the rest pose by either part's joint, the point is clear of the other part: the contact was
  // made by the motion (an arm lowered onto the torso), not built into the body (the torso's blend into the hips).
  Eigen::Vector3d g;
  return coneDistance(primitives_[b], x_a, g) > blend_m_ && coneDistance(primitives_[a], x_b, g) > blend_m_;
}

int PrimitiveBodyCollider::candidateDistances(int i, const Eigen::Vector3d& x, std::array<double, kMaxCandidates>& dist,
                                              std::array<Eigen::Vector3d, kMaxCandidates>& grad) const {
  if (i >= selected_) return 0;
  int count = 0;
  for (; count < kMaxCandidates && candidates_(i, count) >= 0; ++count) {
    dist[count] = coneDistance(posed_[candidates_(i, count)], x, grad[count]);
  }
  return count;
}

Eigen::Vector3d PrimitiveBodyCollider::surfaceMotion(int i, int c, const Eigen::Vector3d& x) const {
  const int j = primitives_[candidates_(i, c)].joint;
  return x - prev_pose_[j] * (pose_inv_[j] * x);
}

void PrimitiveBodyCollider::smoothUnion(int i, const Eigen::Vector3d& x, const std::array<double, kMaxCandidates>& dist,
                                        const std::array<Eigen::Vector3d, kMaxCandidates>& grad,
                                        const std::array<char, kMaxCandidates>& group, char which, int count,
                                        BodyContact& contact) const {
  // Smooth minimum (as in unionDistance) and its gradient: weights 1 - h/2 on the smaller, h/2 on the other.
  int first = 0;
  while (group[first] != which) ++first;
  double d = dist[first];
  Eigen::Vector3d gd = grad[first];
  int nearest = first;
  for (int c = first + 1; c < count; ++c) {
    if (group[c] != which) continue;
    if (dist[c] < dist[nearest]) nearest = c;
    const double h = blend_m_ > 0 ? std::max(blend_m_ - std::abs(d - dist[c]), 0.0) / blend_m_ : 0.0;
    const double w_small = 1.0 - 0.5 * h, w_big = 0.5 * h;
    gd = d < dist[c] ? Eigen::Vector3d(w_small * gd + w_big * grad[c]) : Eigen::Vector3d(w_small * grad[c] + w_big * gd);
    d = std::min(d, dist[c]) - h * h * blend_m_ * 0.25;
  }
  const double gn = gd.norm();
  contact.pinched = false;
  contact.distance_m = d;
  contact.normal = gn > 1e-12 ? Eigen::Vector3d(gd / gn) : Eigen::Vector3d::UnitY();
  contact.surface_motion_m = surfaceMotion(i, nearest, x);
}

bool PrimitiveBodyCollider::query(int i, const Eigen::Vector3d& x, BodyContact& contact) const {
  std::array<double, kMaxCandidates> dist;
  std::array<Eigen::Vector3d, kMaxCandidates> grad;
  const int count = candidateDistances(i, x, dist, grad);
  if (count == 0) return false;
  // Pinched: inside one primitive, within the pinch gap of another whose surface faces it, the two apart here
  // in the rest pose. Of such pairs, the tightest (smallest larger distance) holds the point.
  int p1 = -1, p2 = -1;
  double tightest = pinch_gap_m_;
  for (int a = 0; a < count; ++a) {
    for (int b = a + 1; b < count; ++b) {
      const double outer = std::max(dist[a], dist[b]);
      if (std::min(dist[a], dist[b]) < 0.0 && outer < tightest && grad[a].dot(grad[b]) < kFacing &&
          apart(i, a, b)) {
        tightest = outer;
        p1 = a;
        p2 = b;
      }
    }
  }
  if (p1 >= 0) {
    const Eigen::Vector3d g = grad[p1] - grad[p2];  // d(d1 - d2)/dx
    const double gn = g.norm();
    if (gn > 1e-6) {
      contact.pinched = true;
      contact.normal = g / gn;
      contact.distance_m = (dist[p1] - dist[p2]) / gn;
      contact.surface_motion_m = 0.5 * (surfaceMotion(i, p1, x) + surfaceMotion(i, p2, x));
      return true;
    }
  }
  // Not pinched: the nearer of the body parts (no blend between parts apart at rest: the body's mesh, made in the
  // rest pose, has none where an arm comes down on the torso).
  std::array<BodyContact, kMaxParts> parts;
  const int found = partsOf(i, x, dist, grad, count, parts);
  contact = found == 2 && parts[1].distance_m < parts[0].distance_m ? parts[1] : parts[0];
  return true;
}

int PrimitiveBodyCollider::queryParts(int i, const Eigen::Vector3d& x, std::array<BodyContact, kMaxParts>& parts) const {
  std::array<double, kMaxCandidates> dist;
  std::array<Eigen::Vector3d, kMaxCandidates> grad;
  const int count = candidateDistances(i, x, dist, grad);
  return count == 0 ? 0 : partsOf(i, x, dist, grad, count, parts);
}

int PrimitiveBodyCollider::partsOf(int i, const Eigen::Vector3d& x, const std::array<double, kMaxCandidates>& dist,
                                   const std::array<Eigen::Vector3d, kMaxCandidates>& grad, int count,
                                   std::array<BodyContact, kMaxParts>& parts) const {
  const int nearest = static_cast<int>(std::min_element(dist.begin(), dist.begin() + count) - dist.begin());
  std::array<char, kMaxCandidates> separate;  // per candidate: apart at rest from the nearest
  bool other = false;
  for (int c = 0; c < count; ++c) other = (separate[c] = apart(i, nearest, c)) || other;
  smoothUnion(i, x, dist, grad, separate, 0, count, parts[0]);
  if (!other) return 1;
  smoothUnion(i, x, dist, grad, separate, 1, count, parts[1]);
  return 2;
}

}  // namespace gp
