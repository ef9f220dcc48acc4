#pragma once
// A simulated cloth sequence and its HDF5 file (written by gp simulate).
//
// File layout:
//   rest_vertices  V x 3      float64  the cloth's rest mesh [m] (SMPL-like y-up frame)
//   faces          F x 3      int32
//   positions      T x V x 3  float32  per-frame vertex positions [m]
//   poses          T x 85     float64  garment scenes only: betas (10), pose (72, axis-angle [rad]), trans (3) [m]
//   attributes: scene, scene_yaml (the run's scene with every override: sceneToYaml, cloth_scene.h), material,
//               fps, substeps, package_version, first_motion_frame (frames before it are the garment's pre-roll:
//               recorded, neither trained on nor scored; absent in files made before it, read as 0)

#include <string>
#include <vector>

#include "garment_prediction/core/body/smpl_pose.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp {

constexpr const char* kPackageVersion = "0.1.0";

struct ClothSequence {
  std::string scene;
  std::string scene_yaml;
  std::string material;
  double fps = 30.0;
  int substeps = 0;
  TriangleMesh rest;
  std::vector<MatrixX3fR> frames;  ///< T frames of #V x 3 [m]
  std::vector<SmplPose> poses;     ///< empty, or one per frame
  int first_motion_frame = 0;      ///< frames[first_motion_frame] on are the motion, <= #frames (ClothScene::firstMotionFrame)
  /// False for a file made before the attribute: first_motion_frame is 0 and its pre-roll is not known, which a
  /// reader that skips the pre-roll should say.
  bool first_motion_frame_recorded = true;
};

/// Writes atomically (temporary name, then rename). Throws InputError if frames or poses do not match the rest
/// mesh, FileError if the file cannot be written.
void saveSequence(const ClothSequence& sequence, const std::string& path);

class H5Writer;
class H5Reader;

/// Writes the sequence's datasets and attributes into an open writer (for files that extend the layout).
void writeSequence(const ClothSequence& sequence, H5Writer& out);

/// Reads and validates the sequence's datasets from an open reader. Throws FileError.
ClothSequence readSequence(const H5Reader& in);

/// Reads a mesh stored as a V x 3 float64 dataset and an F x 3 int dataset and validates it (validateMesh).
/// Throws FileError naming the file and `what`.
TriangleMesh readMesh(const H5Reader& in, const std::string& vertices, const std::string& faces, const std::string& what);

/// Reads and validates shapes (frames match the rest mesh, poses match the frames, finite values).
/// Throws FileError naming the file and the dataset.
ClothSequence loadSequence(const std::string& path);

}  // namespace gp
