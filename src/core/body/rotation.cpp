#include "garment_prediction/core/body/rotation.h"

#include <algorithm>
#include <cmath>

namespace gp {

Eigen::Matrix3d axisAngleToMatrix(const Eigen::Vector3d& axis_angle_rad) {
  const double angle = axis_angle_rad.norm();
  if (angle < 1e-12) {
    // First order keeps the map smooth through zero.
    Eigen::Matrix3d K;
    K << 0, -axis_angle_rad.z(), axis_angle_rad.y(), axis_angle_rad.z(), 0, -axis_angle_rad.x(),
        -axis_angle_rad.y(), axis_angle_rad.x(), 0;
    return Eigen::Matrix3d::Identity() + K;
  }
  return Eigen::AngleAxisd(angle, axis_angle_rad / angle).toRotationMatrix();
}

Eigen::Vector3d matrixToAxisAngle(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(Eigen::Quaterniond(R).normalized());
  double angle = aa.angle();
  Eigen::Vector3d axis = aa.axis();
  if (angle > M_PI) {
    angle = 2.0 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

Eigen::Matrix3d rotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

double rotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  const double c = std::clamp(((A.transpose() * B).trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace gp
