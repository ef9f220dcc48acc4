#include "garment_prediction/bench/garment_errors.h"

#include <algorithm>
#include <cmath>

#include "garment_prediction/core/body/mannequin.h"
#include "garment_prediction/core/mesh/self_intersection.h"
#include "garment_prediction/core/physics/primitive_collider.h"

namespace gp {

void addPenetration(const std::vector<MatrixX3fR>& X, const std::vector<SmplPose>& poses, size_t first, size_t skip,
                    const SmplBody& body, GarmentErrors& e) {
  PrimitiveBodyCollider collider(shapedPrimitives(body.model().primitives, body.betas()), MannequinConfig().blend_m);
  long inside = 0, count = 0;
  double depth = 0;
  for (size_t t = skip; t < X.size(); t += 5) {
    collider.setPose(body.skeleton(poses[first + t]).skinning);
    const MatrixX3dR Xd = X[t].cast<double>();
    collider.selectCandidates(Xd, 0.05, 2);
    BodyContact c;
    for (int i = 0; i < Xd.rows(); ++i) {
      ++count;
      if (collider.query(i, Xd.row(i).transpose(), c) && c.distance_m < 0) {
        ++inside;
        depth -= c.distance_m;
      }
    }
  }
  e.inside_pct = count ? 100.0 * inside / count : 0.0;
  e.inside_depth_mm = inside ? 1000.0 * depth / inside : 0.0;
}

void addSelfIntersections(const std::vector<MatrixX3fR>& X, size_t skip, const TriangleMesh& mesh, GarmentErrors& e) {
  double sum = 0, most = 0;
  int count = 0;
  for (size_t t = skip; t < X.size(); t += 20) {
    const double pairs = static_cast<double>(countSelfIntersections(X[t].cast<double>(), mesh.F));
    sum += pairs;
    most = std::max(most, pairs);
    ++count;
  }
  e.self_pairs_mean = count ? sum / count : -1;
  e.self_pairs_max = count ? most : -1;
}

double strainErrorPct(const std::vector<MatrixX3fR>& X, const std::vector<MatrixX3fR>& truth, size_t first,
                      size_t skip, const TriangleMesh& mesh) {
  double sum = 0;
  long count = 0;
  for (size_t t = skip; t < X.size() && first + t < truth.size(); t += 5) {
    for (int f = 0; f < mesh.F.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
        if (a > b) continue;  // interior edges once (border edges once too, either way)
        const double rest = (mesh.V.row(a) - mesh.V.row(b)).norm();
        const double s = (X[t].row(a) - X[t].row(b)).norm() / rest;
        const double s_true = (truth[first + t].row(a) - truth[first + t].row(b)).norm() / rest;
        sum += std::abs(s - s_true);
        ++count;
      }
    }
  }
  return count ? 100.0 * sum / count : 0.0;
}

GarmentErrors garmentErrors(const std::vector<MatrixX3fR>& pred, const std::vector<MatrixX3fR>& truth, size_t first,
                            size_t skip, const std::vector<Region>& labels) {
  std::vector<float> all;
  std::vector<double> per_frame;
  GarmentErrors e;
  double sum = 0, high_sum = 0;
  long high_n = 0;
  for (size_t t = 0; t < pred.size() && first + t < truth.size(); ++t) {
    const Eigen::VectorXf d = 1000.0f * (pred[t] - truth[first + t]).rowwise().norm();
    per_frame.push_back(d.mean());
    if (t < skip) continue;
    for (size_t i = 0; i < labels.size(); ++i) {
      if (labels[i] == Region::kHigh) {
        high_sum += d[i];
        ++high_n;
      }
    }
    all.insert(all.end(), d.data(), d.data() + d.size());
    sum += d.cast<double>().sum();
    e.worst_frame_mm = std::max(e.worst_frame_mm, static_cast<double>(d.mean()));
  }
  auto window = [&](size_t begin, size_t end) {
    double w = 0;
    for (size_t t = begin; t < end; ++t) w += per_frame[t];
    return end > begin ? w / (end - begin) : 0.0;
  };
  const size_t T = per_frame.size();
  e.at_100_mm = window(std::min<size_t>(90, T), std::min<size_t>(110, T));
  e.at_end_mm = window(T > 20 ? T - 20 : 0, T);
  const size_t after_ramp = std::min<size_t>(skip, T), tenth = std::max<size_t>(20, (T - after_ramp) / 10);
  e.first_tenth_mm = window(after_ramp, std::min(T, after_ramp + tenth));
  e.last_tenth_mm = window(T > tenth ? T - tenth : 0, T);
  e.high_mm = high_n ? high_sum / high_n : 0.0;
  if (all.empty()) return e;
  e.mean_mm = sum / all.size();
  std::nth_element(all.begin(), all.begin() + static_cast<long>(0.99 * (all.size() - 1)), all.end());
  e.p99_mm = all[static_cast<size_t>(0.99 * (all.size() - 1))];
  e.max_mm = *std::max_element(all.begin(), all.end());
  return e;
}

}  // namespace gp
