#include "garment_prediction/core/multiprecision/multiprecision_sequence.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"
#include "garment_prediction/core/mesh/mesh_topology.h"

namespace gp {

namespace {
void writeTransfer(H5Writer& out, const std::string& name, const MeshTransfer& t) {
  out.writeInts(name + "_row_start", t.row_start.data(), {t.row_start.size()});
  out.writeInts(name + "_index", t.index.data(), {t.index.size()});
  out.writeDoubles(name + "_weight", t.weight.data(), {t.weight.size()});
}

MeshTransfer readTransfer(const H5Reader& in, const std::string& name, int rows, int sources) {
  MeshTransfer t;
  t.num_sources = sources;
  const H5Array start = in.read(name + "_row_start", {static_cast<size_t>(rows) + 1});
  const H5Array index = in.read(name + "_index", {0});
  const H5Array weight = in.read(name + "_weight", {index.size()});
  t.row_start.assign(start.values.begin(), start.values.end());
  t.index.assign(index.values.begin(), index.values.end());
  t.weight = weight.values;
  try {
    validateTransfer(t, rows, name);
  } catch (const InputError& e) {
    throw FileError(in.path() + ": " + e.what());
  }
  return t;
}

double numberAttribute(const H5Reader& in, const std::string& name) {
  const std::string value = in.attribute(name);
  try {
    return std::stod(value);
  } catch (const std::exception&) {
    throw FileError(in.path() + ": attribute '" + name + "' is missing or not a number");
  }
}
}  // namespace

MultiPrecisionSequence makeMultiPrecision(const ClothSequence& sequence, const MultiPrecisionConfig& config,
                                          MultiPrecisionReport* report) {
  const auto t0 = std::chrono::steady_clock::now();
  MultiPrecisionSequence mp;
  mp.original = sequence.rest;
  mp.sampling = config.sampling;
  mp.coarsening_rate = config.division.coarsening_rate;
  const MeshTopology topology = buildTopology(sequence.rest.F, static_cast<int>(sequence.rest.V.rows()));
  mp.original_degree = deformationDegree(sequence.frames, sequence.rest.F, topology, config.sampling);
  mp.thresholds = config.thresholds ? *config.thresholds
                                    : thresholdsFromFractions(mp.original_degree, config.low_fraction, config.high_fraction);
  const std::vector<Region> labels = classifyVertices(mp.original_degree, mp.thresholds);
  const double degree_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  MultiPrecisionMesh divided = divideMesh(sequence.rest, labels, config.division);

  mp.labels = divided.labels;
  mp.mp_from_original = std::move(divided.mp_from_original);
  mp.original_from_mp = std::move(divided.original_from_mp);
  mp.sequence.scene = sequence.scene;
  mp.sequence.scene_yaml = sequence.scene_yaml;
  mp.sequence.material = sequence.material;
  mp.sequence.fps = sequence.fps;
  mp.sequence.substeps = sequence.substeps;
  mp.sequence.poses = sequence.poses;
  mp.sequence.rest = divided.mesh;
  mp.sequence.frames.resize(sequence.frames.size());
  double error_sum = 0.0, error_max = 0.0;
  MatrixX3dR back;
  for (size_t t = 0; t < sequence.frames.size(); ++t) {
    mp.mp_from_original.apply(sequence.frames[t], mp.sequence.frames[t]);
    mp.original_from_mp.apply(mp.sequence.frames[t], back);
    const Eigen::VectorXd err = (back - sequence.frames[t].cast<double>()).rowwise().norm();
    error_sum += err.sum();
    error_max = std::max(error_max, err.maxCoeff());
  }
  if (report) {
    *report = MultiPrecisionReport{};
    for (const Region r : labels) {
      (r == Region::kLow ? report->low : r == Region::kMedium ? report->medium : report->high) += 1;
    }
    report->degree_ms = degree_ms;
    report->division = divided.timings;
    report->total_ms = degree_ms + divided.timings.refine_ms + divided.timings.coarsen_ms + divided.timings.correspondence_ms;
    report->mean_error_m = error_sum / (static_cast<double>(sequence.frames.size()) * sequence.rest.V.rows());
    report->max_error_m = error_max;
    report->removed_vertices = divided.removed_vertices;
    report->refined_faces = divided.refined_faces;
    report->transition_faces = divided.transition_faces;
    report->original_min_angle_deg = minCornerAngle(sequence.rest) * 180.0 / M_PI;
    report->min_angle_deg = minCornerAngle(mp.sequence.rest) * 180.0 / M_PI;
  }
  return mp;
}

void saveMultiPrecision(const MultiPrecisionSequence& mp, const std::string& path) {
  const size_t n_mp = mp.sequence.rest.V.rows(), n = mp.original.V.rows();
  if (mp.labels.size() != n_mp) throw InputError("multi-precision file: labels do not match the mesh");
  if (static_cast<size_t>(mp.original_degree.size()) != n) throw InputError("multi-precision file: degree does not match the original mesh");
  validateTransfer(mp.mp_from_original, static_cast<int>(n_mp), "mp_from_original");
  validateTransfer(mp.original_from_mp, static_cast<int>(n), "original_from_mp");
  validateMesh(mp.original, "multi-precision file: original mesh");
  H5Writer out(path);
  writeSequence(mp.sequence, out);
  std::vector<int> labels;
  for (const Region r : mp.labels) labels.push_back(static_cast<int>(r));
  out.writeInts("mp_labels", labels.data(), {n_mp});
  out.writeDoubles("original_rest_vertices", mp.original.V.data(), {n, 3});
  out.writeInts("original_faces", mp.original.F.data(), {static_cast<size_t>(mp.original.F.rows()), 3});
  out.writeDoubles("original_degree", mp.original_degree.data(), {n});
  writeTransfer(out, "mp_from_original", mp.mp_from_original);
  writeTransfer(out, "original_from_mp", mp.original_from_mp);
  out.setAttribute("t_low", mp.thresholds.t_low);
  out.setAttribute("t_high", mp.thresholds.t_high);
  out.setAttribute("samples", std::to_string(mp.sampling.samples));
  out.setAttribute("interval_frames", std::to_string(mp.sampling.interval_frames));
  out.setAttribute("first_frame", std::to_string(mp.sampling.first_frame));
  out.setAttribute("coarsening_rate", mp.coarsening_rate);
  out.setAttribute("source_sequence", mp.source_sequence);
  out.commit();
}

MultiPrecisionSequence loadMultiPrecision(const std::string& path) {
  const H5Reader in(path);
  MultiPrecisionSequence mp;
  mp.sequence = readSequence(in);
  const size_t n_mp = mp.sequence.rest.V.rows();
  const H5Array labels = in.read("mp_labels", {n_mp});
  for (const double l : labels.values) {
    if (l != 0 && l != 1 && l != 2) throw FileError(path + ": 'mp_labels' has a value other than 0, 1, 2");
    mp.labels.push_back(static_cast<Region>(static_cast<int>(l)));
  }
  mp.original = readMesh(in, "original_rest_vertices", "original_faces", "original mesh");
  const int n = static_cast<int>(mp.original.V.rows());
  const H5Array degree = in.read("original_degree", {static_cast<size_t>(n)});
  mp.original_degree = Eigen::Map<const Eigen::VectorXd>(degree.values.data(), n);
  mp.mp_from_original = readTransfer(in, "mp_from_original", static_cast<int>(n_mp), n);
  mp.original_from_mp = readTransfer(in, "original_from_mp", n, static_cast<int>(n_mp));
  mp.thresholds = {numberAttribute(in, "t_low"), numberAttribute(in, "t_high")};
  mp.sampling.samples = static_cast<int>(numberAttribute(in, "samples"));
  mp.sampling.interval_frames = static_cast<int>(numberAttribute(in, "interval_frames"));
  mp.sampling.first_frame = static_cast<int>(numberAttribute(in, "first_frame"));
  mp.coarsening_rate = numberAttribute(in, "coarsening_rate");
  mp.source_sequence = in.attribute("source_sequence");
  return mp;
}

}  // namespace gp
