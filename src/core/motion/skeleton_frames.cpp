#include "garment_prediction/core/motion/skeleton_frames.h"

#include <cmath>
#include <utility>

#include "garment_prediction/core/util/error.h"

namespace gp {

RestPoseSource parseRestPoseSource(const std::string& text) {
  if (text == "zero") return RestPoseSource::kZeroRotations;
  if (text == "first") return RestPoseSource::kFirstSnapshot;
  throw InputError("rest pose must be 'zero' or 'first', got '" + text + "'");
}

SkeletonFrames::SkeletonFrames(std::vector<std::string> names, std::vector<int> parents, RestPoseSource rest)
    : names_(std::move(names)), parents_(std::move(parents)), rest_(rest) {
  if (names_.empty() || names_.size() != parents_.size()) throw InputError("skeleton frames: names and parents differ");
  for (size_t k = 0; k < parents_.size(); ++k) {
    const int p = parents_[k];
    if ((k == 0) != (p < 0) || p >= static_cast<int>(k)) {
      throw InputError("skeleton frames: '" + names_[k] + "' must come after its parent, and only the first is a root");
    }
  }
}

namespace {
void checkSnapshot(const std::vector<Eigen::Isometry3d>& T, const std::vector<std::string>& names) {
  if (T.size() != names.size()) throw InputError("skeleton frames: snapshot has the wrong number of frames");
  for (size_t k = 0; k < T.size(); ++k) {
    const Eigen::Matrix3d R = T[k].linear();
    if (!T[k].matrix().allFinite() || !(R.transpose() * R).isIdentity(1e-6) || !(R.determinant() > 0)) {
      throw InputError("skeleton frames: the pose of '" + names[k] + "' is not a finite rigid transform");
    }
  }
}
}  // namespace

RestSkeleton SkeletonFrames::calibrate(const std::vector<Eigen::Isometry3d>& T) {
  checkSnapshot(T, names_);
  RestSkeleton rest;
  rest.names = names_;
  rest.parents = parents_;
  rest.positions.resize(names_.size());
  rest_rotation_inverse_.assign(names_.size(), Eigen::Quaterniond::Identity());
  for (size_t k = 0; k < names_.size(); ++k) {
    const int p = parents_[k];
    if (rest_ == RestPoseSource::kFirstSnapshot) {
      rest.positions[k] = T[k].translation();
      rest_rotation_inverse_[k] = Eigen::Quaterniond(T[k].linear()).conjugate();
    } else {
      // The translation in the parent (a BVH offset), chained with every rotation at identity.
      rest.positions[k] = p < 0 ? Eigen::Vector3d::Zero()
                                : Eigen::Vector3d(rest.positions[p] + (T[p].inverse() * T[k]).translation());
    }
  }
  calibrated_ = true;
  return rest;
}

void SkeletonFrames::rotations(const std::vector<Eigen::Isometry3d>& T, std::vector<Eigen::Quaterniond>& out) const {
  out.resize(T.size());
  for (size_t k = 0; k < T.size(); ++k) out[k] = Eigen::Quaterniond(T[k].linear()) * rest_rotation_inverse_[k];
}

}  // namespace gp
