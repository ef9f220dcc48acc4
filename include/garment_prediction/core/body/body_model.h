#pragma once
// The SMPL-format body model and its HDF5 file.
//
// File format: one HDF5 file with SMPL's own array names and shapes (V vertices, F faces):
//   v_template    V x 3        float64  rest vertices [m], SMPL frame (y up)
//   f             F x 3        int      triangles
//   J_regressor   24 x V       float64  joint regressor (dense; SMPL's sparse matrix densified)
//   weights       V x 24       float64  skinning weights, rows sum to 1
//   posedirs      V x 3 x 207  float64  pose blend shapes
//   shapedirs     V x 3 x B    float64  shape blend shapes, B >= 10 (the first 10 are used)
//   kintree_table 2 x 24       int      row 0: parent of each joint (root: any negative or 2^32-1)
// Optional, written for the procedural mannequin (see mannequin.h):
//   primitives            N x 10      float64  joint, region, a(3), b(3), radius_a, radius_b [m]
//   primitive_shapedirs   N x 8 x 10  float64  d(a, b, radius_a, radius_b)/d(beta)

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "garment_prediction/core/body/body_primitive.h"
#include "garment_prediction/core/body/smpl_joints.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

struct BodyModel {
  MatrixX3dR v_template;                 ///< V x 3 [m]
  MatrixX3iR faces;                      ///< F x 3
  Eigen::MatrixXd j_regressor;           ///< 24 x V
  Eigen::MatrixXd weights;               ///< V x 24
  Eigen::MatrixXd posedirs;              ///< 3V x 207, row 3*v + axis
  Eigen::MatrixXd shapedirs;             ///< 3V x 10, row 3*v + axis
  std::array<int, kNumJoints> parents = kSmplParents;
  std::vector<BodyPrimitive> primitives;  ///< analytic shape; empty for meshes without one (e.g. SMPL)

  int numVertices() const { return static_cast<int>(v_template.rows()); }
  /// True if any pose blend shape is non-zero (the skinning then needs the per-frame pose-blend pass).
  bool hasPoseBlendShapes() const;
};

/// Throws InputError naming the first array whose shape or content is wrong.
void validateBodyModel(const BodyModel& model);

/// Reads a body model; throws FileError naming the file and the missing or malformed array.
BodyModel loadBodyModel(const std::string& path);

/// Writes a body model atomically (temporary file, then rename); throws FileError.
void saveBodyModel(const BodyModel& model, const std::string& path);

}  // namespace gp
