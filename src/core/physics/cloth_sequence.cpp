#include "garment_prediction/core/physics/cloth_sequence.h"

#include <cmath>
#include <exception>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"

namespace gp {

void saveSequence(const ClothSequence& s, const std::string& path) {
  H5Writer out(path);
  writeSequence(s, out);
  out.commit();
}

void writeSequence(const ClothSequence& s, H5Writer& out) {
  validateMesh(s.rest, "sequence rest mesh");
  const size_t V = s.rest.V.rows(), T = s.frames.size();
  if (T == 0) throw InputError("sequence has no frames");
  std::vector<float> positions;
  positions.reserve(T * V * 3);
  for (size_t t = 0; t < T; ++t) {
    if (static_cast<size_t>(s.frames[t].rows()) != V) throw InputError("frame " + std::to_string(t) + " has the wrong vertex count");
    positions.insert(positions.end(), s.frames[t].data(), s.frames[t].data() + 3 * V);
  }
  if (!s.poses.empty() && s.poses.size() != T) throw InputError("sequence has poses for some frames only");
  if (s.first_motion_frame < 0 || static_cast<size_t>(s.first_motion_frame) > T) {
    throw InputError("sequence's first motion frame " + std::to_string(s.first_motion_frame) + " is past its " +
                     std::to_string(T) + " frames");
  }
  out.writeDoubles("rest_vertices", s.rest.V.data(), {V, 3});
  out.writeInts("faces", s.rest.F.data(), {static_cast<size_t>(s.rest.F.rows()), 3});
  out.writeFloats("positions", positions.data(), {T, V, 3});
  if (!s.poses.empty()) {
    std::vector<double> poses;
    for (const SmplPose& p : s.poses) {
      poses.insert(poses.end(), p.betas.data(), p.betas.data() + kNumBetas);
      poses.insert(poses.end(), p.pose_rad.data(), p.pose_rad.data() + kPoseDim);
      poses.insert(poses.end(), p.trans_m.data(), p.trans_m.data() + 3);
    }
    out.writeDoubles("poses", poses.data(), {T, kNumBetas + kPoseDim + 3});
  }
  out.setAttribute("scene", s.scene);
  out.setAttribute("scene_yaml", s.scene_yaml);
  out.setAttribute("material", s.material);
  out.setAttribute("fps", s.fps);
  out.setAttribute("substeps", std::to_string(s.substeps));
  out.setAttribute("package_version", kPackageVersion);
  out.setAttribute("first_motion_frame", std::to_string(s.first_motion_frame));
}

TriangleMesh readMesh(const H5Reader& in, const std::string& vertices, const std::string& faces, const std::string& what) {
  TriangleMesh mesh;
  const H5Array V = in.read(vertices, {0, 3});
  mesh.V = Eigen::Map<const MatrixX3dR>(V.values.data(), V.dims[0], 3);
  const H5Array F = in.read(faces, {0, 3});
  mesh.F.resize(F.dims[0], 3);
  for (size_t i = 0; i < F.size(); ++i) mesh.F.data()[i] = static_cast<int>(F.values[i]);
  try {
    validateMesh(mesh, in.path() + ": " + what);
  } catch (const InputError& e) {
    throw FileError(e.what());
  }
  return mesh;
}

ClothSequence loadSequence(const std::string& path) { return readSequence(H5Reader(path)); }

ClothSequence readSequence(const H5Reader& in) {
  const std::string& path = in.path();
  ClothSequence s;
  s.rest = readMesh(in, "rest_vertices", "faces", "rest mesh");
  const size_t V = s.rest.V.rows();
  const H5Array pos = in.read("positions", {0, V, 3});
  const size_t T = pos.dims[0];
  s.frames.resize(T);
  for (size_t t = 0; t < T; ++t) {
    s.frames[t].resize(V, 3);
    for (size_t k = 0; k < 3 * V; ++k) {
      const double x = pos.values[t * 3 * V + k];
      if (!std::isfinite(x)) throw FileError(path + ": 'positions' is not finite at frame " + std::to_string(t));
      s.frames[t].data()[k] = static_cast<float>(x);
    }
  }
  if (in.has("poses")) {
    const H5Array poses = in.read("poses", {T, kNumBetas + kPoseDim + 3});
    s.poses.resize(T);
    for (size_t t = 0; t < T; ++t) {
      const double* p = &poses.values[t * (kNumBetas + kPoseDim + 3)];
      s.poses[t].betas = Eigen::Map<const Betas>(p);
      s.poses[t].pose_rad = Eigen::Map<const Eigen::Matrix<double, kPoseDim, 1>>(p + kNumBetas);
      s.poses[t].trans_m = Eigen::Map<const Eigen::Vector3d>(p + kNumBetas + kPoseDim);
    }
  }
  s.scene = in.attribute("scene");
  s.scene_yaml = in.attribute("scene_yaml");
  s.material = in.attribute("material");
  const std::string fps = in.attribute("fps");
  s.fps = fps.empty() ? 0.0 : std::stod(fps);
  const std::string substeps = in.attribute("substeps");
  s.substeps = substeps.empty() ? 0 : std::stoi(substeps);
  if (!(s.fps > 0)) throw FileError(path + ": attribute 'fps' is missing or not positive");
  const std::string first = in.attribute("first_motion_frame");
  s.first_motion_frame_recorded = !first.empty();
  if (s.first_motion_frame_recorded) {
    size_t used = 0;
    long value = -1;
    try {
      value = std::stol(first, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != first.size() || value < 0 || value > static_cast<long>(T)) {
      throw FileError(path + ": attribute 'first_motion_frame' '" + first + "' is past its " +
                      std::to_string(T) + " frames");
    }
    s.first_motion_frame = static_cast<int>(value);
  }
  return s;
}

}  // namespace gp
