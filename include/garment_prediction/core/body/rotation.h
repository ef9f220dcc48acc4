#pragma once
// Rotation helpers shared by the body model, motion import and playback.

#include <Eigen/Geometry>

namespace gp {

/// Rotation matrix of an axis-angle vector [rad] (Rodrigues); exact and finite near zero.
Eigen::Matrix3d axisAngleToMatrix(const Eigen::Vector3d& axis_angle_rad);

/// Axis-angle vector [rad] of a rotation matrix, angle in [0, pi].
Eigen::Vector3d matrixToAxisAngle(const Eigen::Matrix3d& R);

/// Smallest rotation taking direction `from` onto direction `to` (both non-zero).
Eigen::Matrix3d rotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

/// Angle between two rotations [rad].
double rotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

}  // namespace gp
