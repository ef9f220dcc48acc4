#pragma once
// The closest point on a triangle, as barycentric coordinates (Ericson, Real-Time Collision Detection, 5.1.5).

#include <Eigen/Core>

namespace gp {

/// Barycentric coordinates (w_a, w_b, w_c), each >= 0 and summing to 1, of the point of triangle abc closest to p.
/// Degenerate triangles (coincident corners, collinear corners) give the closest point of their nearest edge; the
/// result is finite for any finite input.
Eigen::Vector3d closestPointBarycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& c);

}  // namespace gp

namespace gp {

/// Parameters (s, t), each in [0, 1], of the closest points p0 + s (p1 - p0) and q0 + t (q1 - q0) of two segments
/// (Ericson 5.1.9). Parallel segments give one pair of closest points among many; point-like segments their point.
Eigen::Vector2d closestSegmentParameters(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                         const Eigen::Vector3d& q1);

}  // namespace gp
