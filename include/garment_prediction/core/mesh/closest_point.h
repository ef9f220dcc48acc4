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
