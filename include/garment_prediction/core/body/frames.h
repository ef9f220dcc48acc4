#pragma once
// The one place SMPL's y-up body frame meets REP-103's z-up frame.

#include <Eigen/Core>

namespace gp {

/// Rotation taking SMPL coordinates (x left, y up, z forward) to ROS coordinates (x forward, y left, z up):
/// p_ros = R_ros_smpl * p_smpl, i.e. (x, y, z)_ros = (z, x, y)_smpl. A proper rotation (det +1).
inline Eigen::Matrix3d rosFromSmpl() {
  Eigen::Matrix3d R;
  R << 0, 0, 1,  //
      1, 0, 0,   //
      0, 1, 0;
  return R;
}

/// A point or direction from SMPL's frame to ROS's (the same map as rosFromSmpl(), without the multiply).
template <typename T>
Eigen::Matrix<T, 3, 1> smplToRos(const Eigen::Matrix<T, 3, 1>& p_smpl) {
  return {p_smpl.z(), p_smpl.x(), p_smpl.y()};
}

/// The inverse: a point or direction from ROS's frame to SMPL's, (x, y, z)_smpl = (y, z, x)_ros.
template <typename T>
Eigen::Matrix<T, 3, 1> rosToSmpl(const Eigen::Matrix<T, 3, 1>& p_ros) {
  return {p_ros.y(), p_ros.z(), p_ros.x()};
}

}  // namespace gp
