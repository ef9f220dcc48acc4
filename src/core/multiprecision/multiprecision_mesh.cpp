#include "garment_prediction/core/multiprecision/multiprecision_mesh.h"

#include <chrono>
#include <cmath>
#include <string>

#include "garment_prediction/core/multiprecision/adaptive_loop.h"
#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/mesh/mesh_processing.h"
#include "garment_prediction/core/mesh/mesh_topology.h"
#include "garment_prediction/core/multiprecision/region_coarsening.h"

namespace gp {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Appends row `row` of `from` to `to`.
void copyRow(const MeshTransfer& from, int row, MeshTransfer& to) {
  std::vector<std::pair<int, double>> entries;
  for (int k = from.row_start[row]; k < from.row_start[row + 1]; ++k) entries.emplace_back(from.index[k], from.weight[k]);
  to.addRow(entries);
}
}  // namespace

MultiPrecisionMesh divideMesh(const TriangleMesh& rest, const std::vector<Region>& labels, const DivisionConfig& config) {
  validateMesh(rest, "multi-precision input mesh");
  const int nv = static_cast<int>(rest.V.rows()), nf = static_cast<int>(rest.F.rows());
  if (static_cast<int>(labels.size()) != nv) {
    throw InputError("multi-precision: " + std::to_string(labels.size()) + " region labels for " + std::to_string(nv) +
                     " vertices");
  }
  if (!(config.coarsening_rate > 0.0 && config.coarsening_rate <= 1.0)) {
    throw InputError("multi-precision: coarsening rate " + std::to_string(config.coarsening_rate) + " is not in (0, 1]");
  }
  if (!(config.max_edge_ratio >= 0.0)) throw InputError("multi-precision: max_edge_ratio must not be negative");
  if (!(config.min_angle_deg >= 0.0 && config.min_angle_deg < 60.0)) {
    throw InputError("multi-precision: min_angle_deg must be in [0, 60)");
  }
  if (config.min_high_corners < 1 || config.min_high_corners > 3) {
    throw InputError("multi-precision: min_high_corners must be 1, 2 or 3");
  }
  const MeshTopology topology = buildTopology(rest.F, nv);
  MultiPrecisionMesh mp;

  auto t0 = std::chrono::steady_clock::now();
  std::vector<char> refine(nf, 0);
  for (int f = 0; f < nf; ++f) {
    int high = 0;
    for (int k = 0; k < 3; ++k) high += labels[rest.F(f, k)] == Region::kHigh ? 1 : 0;
    refine[f] = high >= config.min_high_corners;
  }
  LoopConfig loop;
  loop.smooth_original_vertices = config.smooth_original_vertices;
  const RefinedMesh refined = refineLoopRedGreen(rest, topology, refine, loop);
  mp.refined_faces = refined.num_red;
  mp.transition_faces = refined.num_green;
  std::vector<Region> refined_labels(labels);
  refined_labels.resize(refined.mesh.V.rows(), Region::kHigh);
  mp.timings.refine_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  std::vector<char> low_face(refined.mesh.F.rows(), 0);
  for (int f = 0; f < refined.mesh.F.rows(); ++f) {
    low_face[f] = refined_labels[refined.mesh.F(f, 0)] == Region::kLow && refined_labels[refined.mesh.F(f, 1)] == Region::kLow &&
                  refined_labels[refined.mesh.F(f, 2)] == Region::kLow;
  }
  int n_low = 0;
  for (const Region r : labels) n_low += r == Region::kLow ? 1 : 0;
  const int remove = n_low - static_cast<int>(std::lround(config.coarsening_rate * n_low));
  CoarseningLimits limits;
  limits.max_edge_m = config.max_edge_ratio * meanEdgeLength(rest);
  limits.min_angle_deg = config.min_angle_deg;
  const CoarsenedMesh coarse = coarsenRegion(refined.mesh, low_face, remove, limits);
  mp.removed_vertices = coarse.removed_vertices;
  mp.timings.coarsen_ms = msSince(t0);

  t0 = std::chrono::steady_clock::now();
  // Closest points keep to their own layer of cloth (normals) within a few edges of the nearest surface.
  const double search_m = 2.0 * meanEdgeLength(rest);
  const int n_mp = static_cast<int>(coarse.mesh.V.rows());
  const MatrixX3dR coarse_normals = vertexNormals(coarse.mesh);
  MatrixX3dR placed_points(n_mp, 3), placed_normals(n_mp, 3);
  int n_placed = 0;
  for (int i = 0; i < n_mp; ++i) {
    if (coarse.source_vertex[i] >= 0) continue;
    placed_points.row(n_placed) = coarse.mesh.V.row(i);
    placed_normals.row(n_placed++) = coarse_normals.row(i);
  }
  placed_points.conservativeResize(n_placed, 3);
  placed_normals.conservativeResize(n_placed, 3);
  const MeshTransfer placed = closestPointTransfer(rest, placed_points, placed_normals, search_m);
  mp.mp_from_original.num_sources = nv;
  mp.labels.resize(n_mp);
  std::vector<int> mp_of_original(nv, -1);
  for (int i = 0, p = 0; i < n_mp; ++i) {
    const int s = coarse.source_vertex[i];
    if (s >= 0) {
      copyRow(refined.from_source, s, mp.mp_from_original);
      mp.labels[i] = refined_labels[s];
      const bool identity = refined.from_source.row_start[s + 1] - refined.from_source.row_start[s] == 1;
      if (s < nv && identity) mp_of_original[s] = i;
    } else {
      copyRow(placed, p++, mp.mp_from_original);
      mp.labels[i] = Region::kLow;
    }
  }
  mp.mesh.F = coarse.mesh.F;
  mp.mp_from_original.apply(rest.V, mp.mesh.V);

  const MatrixX3dR rest_normals = vertexNormals(rest);
  MatrixX3dR lost(nv, 3), lost_normals(nv, 3);
  int n_lost = 0;
  for (int v = 0; v < nv; ++v) {
    if (mp_of_original[v] >= 0) continue;
    lost.row(n_lost) = rest.V.row(v);
    lost_normals.row(n_lost++) = rest_normals.row(v);
  }
  lost.conservativeResize(n_lost, 3);
  lost_normals.conservativeResize(n_lost, 3);
  const MeshTransfer lost_rows = closestPointTransfer(mp.mesh, lost, lost_normals, search_m);
  mp.original_from_mp.num_sources = n_mp;
  for (int v = 0, k = 0; v < nv; ++v) {
    if (mp_of_original[v] >= 0) {
      mp.original_from_mp.addRow({{mp_of_original[v], 1.0}});
    } else {
      copyRow(lost_rows, k++, mp.original_from_mp);
    }
  }
  mp.timings.correspondence_ms = msSince(t0);
  if (!isManifoldOriented(mp.mesh)) throw Error("multi-precision: the divided mesh failed CGAL's validity check");
  return mp;
}

Eigen::VectorXd roundTripError(const MultiPrecisionMesh& mp, const MatrixX3fR& frame) {
  MatrixX3dR on_mp, back;
  mp.mp_from_original.apply(frame, on_mp);
  mp.original_from_mp.apply(on_mp, back);
  return (back - frame.cast<double>()).rowwise().norm();
}

}  // namespace gp
