#include "garment_prediction/core/body/body_model.h"

#include <cmath>

#include "garment_prediction/core/util/error.h"
#include "garment_prediction/core/util/h5_io.h"

namespace gp {

namespace {
constexpr int kPrimitiveColumns = 10;

void require(bool ok, const std::string& msg) {
  if (!ok) throw InputError("body model: " + msg);
}
}  // namespace

bool BodyModel::hasPoseBlendShapes() const { return posedirs.size() > 0 && posedirs.cwiseAbs().maxCoeff() > 0.0; }

void validateBodyModel(const BodyModel& m) {
  const int V = m.numVertices();
  require(V >= 4, "v_template has " + std::to_string(V) + " vertices");
  require(m.v_template.allFinite(), "v_template is not finite");
  require(m.faces.rows() > 0, "f has no faces");
  require(m.faces.minCoeff() >= 0 && m.faces.maxCoeff() < V, "f indexes a vertex outside v_template");
  require(m.j_regressor.rows() == kNumJoints && m.j_regressor.cols() == V,
          "J_regressor is " + std::to_string(m.j_regressor.rows()) + " x " + std::to_string(m.j_regressor.cols()) +
              ", expected 24 x " + std::to_string(V));
  require(m.j_regressor.allFinite(), "J_regressor is not finite");
  require(m.weights.rows() == V && m.weights.cols() == kNumJoints,
          "weights is " + std::to_string(m.weights.rows()) + " x " + std::to_string(m.weights.cols()) +
              ", expected " + std::to_string(V) + " x 24");
  require(m.weights.allFinite() && m.weights.minCoeff() >= -1e-6, "weights are not finite and non-negative");
  for (int i = 0; i < V; ++i) {
    const double s = m.weights.row(i).sum();
    require(std::abs(s - 1.0) < 1e-3, "weights of vertex " + std::to_string(i) + " sum to " + std::to_string(s));
  }
  require(m.posedirs.rows() == 3 * V && m.posedirs.cols() == kPoseFeatureDim,
          "posedirs has the wrong shape (expected V x 3 x 207)");
  require(m.posedirs.allFinite(), "posedirs is not finite");
  require(m.shapedirs.rows() == 3 * V && m.shapedirs.cols() == kNumBetas,
          "shapedirs has the wrong shape (expected V x 3 x 10)");
  require(m.shapedirs.allFinite(), "shapedirs is not finite");
  require(m.parents[0] < 0, "kintree_table: joint 0 must be the root");
  for (int j = 1; j < kNumJoints; ++j) {
    require(m.parents[j] >= 0 && m.parents[j] < j,
            "kintree_table: parent of joint " + std::to_string(j) + " must precede it");
  }
}

BodyModel loadBodyModel(const std::string& path) {
  const H5Reader in(path);
  BodyModel m;
  const H5Array vt = in.read("v_template", {0, 3});
  const size_t V = vt.dims[0];
  m.v_template = Eigen::Map<const MatrixX3dR>(vt.values.data(), V, 3);
  // Checked before the large arrays are read: a file with a broken template costs nothing more.
  if (!m.v_template.allFinite()) throw FileError(path + ": v_template is not finite");

  const H5Array f = in.read("f", {0, 3});
  m.faces.resize(f.dims[0], 3);
  for (size_t i = 0; i < f.size(); ++i) {
    const double x = f.values[i];
    if (!(x >= 0 && x < V && x == std::floor(x))) {
      throw FileError(path + ": dataset 'f' has index " + std::to_string(x) + " outside [0, " + std::to_string(V) + ")");
    }
    m.faces.data()[i] = static_cast<int>(x);
  }

  const H5Array jr = in.read("J_regressor", {kNumJoints, V});
  m.j_regressor = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      jr.values.data(), kNumJoints, V);
  const H5Array w = in.read("weights", {V, kNumJoints});
  m.weights = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      w.values.data(), V, kNumJoints);
  const H5Array pd = in.read("posedirs", {V, 3, kPoseFeatureDim});
  m.posedirs = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      pd.values.data(), 3 * V, kPoseFeatureDim);
  const H5Array sd = in.read("shapedirs", {V, 3, 0});
  if (sd.dims[2] < kNumBetas) {
    throw FileError(path + ": dataset 'shapedirs' has " + std::to_string(sd.dims[2]) + " shape directions, expected >= 10");
  }
  m.shapedirs.resize(3 * V, kNumBetas);
  for (size_t r = 0; r < 3 * V; ++r) {
    for (int k = 0; k < kNumBetas; ++k) m.shapedirs(r, k) = sd.values[r * sd.dims[2] + k];
  }
  const H5Array kt = in.read("kintree_table", {2, kNumJoints});
  for (int j = 0; j < kNumJoints; ++j) {
    const double p = kt.values[j];
    // SMPL stores the root's parent as 2^32 - 1 (uint32); any value outside [0, 24) means "none".
    m.parents[j] = (p >= 0 && p < kNumJoints) ? static_cast<int>(p) : -1;
  }
  if (in.has("primitives")) {
    const H5Array pr = in.read("primitives", {0, kPrimitiveColumns});
    const size_t n = pr.dims[0];
    H5Array psd;
    const bool has_dirs = in.has("primitive_shapedirs");
    if (has_dirs) psd = in.read("primitive_shapedirs", {n, 8, kNumBetas});
    for (size_t i = 0; i < n; ++i) {
      const double* r = &pr.values[i * kPrimitiveColumns];
      BodyPrimitive q;
      if (!(r[0] >= 0 && r[0] < kNumJoints) || !(r[1] >= 0 && r[1] <= static_cast<int>(BodyRegion::kFoot))) {
        throw FileError(path + ": dataset 'primitives' row " + std::to_string(i) + " has an invalid joint or region");
      }
      q.joint = static_cast<int>(r[0]);
      q.region = static_cast<BodyRegion>(static_cast<int>(r[1]));
      q.a_m = Eigen::Vector3d(r[2], r[3], r[4]);
      q.b_m = Eigen::Vector3d(r[5], r[6], r[7]);
      q.ra_m = r[8];
      q.rb_m = r[9];
      if (!(q.ra_m > 0 && q.rb_m > 0) || !q.a_m.allFinite() || !q.b_m.allFinite()) {
        throw FileError(path + ": dataset 'primitives' row " + std::to_string(i) + " is not a valid round cone");
      }
      if (has_dirs) {
        q.shape_dirs = Eigen::Map<const Eigen::Matrix<double, 8, kNumBetas, Eigen::RowMajor>>(&psd.values[i * 8 * kNumBetas]);
      }
      m.primitives.push_back(q);
    }
  }
  try {
    validateBodyModel(m);
  } catch (const InputError& e) {
    throw FileError(path + ": " + e.what());
  }
  return m;
}

void saveBodyModel(const BodyModel& m, const std::string& path) {
  validateBodyModel(m);
  const size_t V = m.numVertices();
  H5Writer out(path);
  out.writeDoubles("v_template", m.v_template.data(), {V, 3});
  out.writeInts("f", m.faces.data(), {static_cast<size_t>(m.faces.rows()), 3});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jr = m.j_regressor;
  out.writeDoubles("J_regressor", jr.data(), {kNumJoints, V});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> w = m.weights;
  out.writeDoubles("weights", w.data(), {V, kNumJoints});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> pd = m.posedirs;
  out.writeDoubles("posedirs", pd.data(), {V, 3, kPoseFeatureDim});
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> sd = m.shapedirs;
  out.writeDoubles("shapedirs", sd.data(), {V, 3, kNumBetas});
  std::vector<int> kt(2 * kNumJoints);
  for (int j = 0; j < kNumJoints; ++j) {
    kt[j] = m.parents[j];
    kt[kNumJoints + j] = j;
  }
  out.writeInts("kintree_table", kt.data(), {2, kNumJoints});
  if (!m.primitives.empty()) {
    const size_t n = m.primitives.size();
    std::vector<double> pr;
    std::vector<double> psd;
    for (const BodyPrimitive& q : m.primitives) {
      pr.insert(pr.end(), {double(q.joint), double(static_cast<int>(q.region)), q.a_m.x(), q.a_m.y(), q.a_m.z(),
                           q.b_m.x(), q.b_m.y(), q.b_m.z(), q.ra_m, q.rb_m});
      const Eigen::Matrix<double, 8, kNumBetas, Eigen::RowMajor> d = q.shape_dirs;
      psd.insert(psd.end(), d.data(), d.data() + d.size());
    }
    out.writeDoubles("primitives", pr.data(), {n, kPrimitiveColumns});
    out.writeDoubles("primitive_shapedirs", psd.data(), {n, 8, kNumBetas});
  }
  out.setAttribute("format", "garment_prediction body model (SMPL array names)");
  out.commit();
}

}  // namespace gp
