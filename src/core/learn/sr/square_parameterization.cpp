#include "garment_prediction/core/learn/sr/square_parameterization.h"

#include <cmath>
#include <iostream>
#include <sstream>

#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Error_code.h>
#include <CGAL/Surface_mesh_parameterization/Iterative_authalic_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Square_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "garment_prediction/core/util/error.h"

namespace gp {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = Mesh::Vertex_index;
namespace SMP = CGAL::Surface_mesh_parameterization;
}  // namespace

MatrixX2dR squareParameterization(const TriangleMesh& mesh, ParameterizationMethod method,
                                  ParameterizationReport* report, int iterations) {
  validateMesh(mesh, "parameterized mesh");
  Mesh sm;
  std::vector<VertexIndex> vid(mesh.V.rows());
  for (int i = 0; i < mesh.V.rows(); ++i) vid[i] = sm.add_vertex(Kernel::Point_3(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)));
  for (int f = 0; f < mesh.F.rows(); ++f) {
    if (sm.add_face(vid[mesh.F(f, 0)], vid[mesh.F(f, 1)], vid[mesh.F(f, 2)]) == Mesh::null_face()) {
      throw InputError("parameterization: face " + std::to_string(f) + " makes the mesh non-manifold");
    }
  }
  std::vector<Mesh::Halfedge_index> borders;
  CGAL::Polygon_mesh_processing::extract_boundary_cycles(sm, std::back_inserter(borders));
  if (borders.size() != 1) {
    throw InputError("parameterization: the mesh has " + std::to_string(borders.size()) +
                     " boundaries; a square parameterization needs exactly one (cut the mesh first)");
  }
  const Mesh::Halfedge_index bhd = CGAL::Polygon_mesh_processing::longest_border(sm).first;
  auto uv_map = sm.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
  using Border = SMP::Square_border_arc_length_parameterizer_3<Mesh>;
  SMP::Error_code err;
  if (method == ParameterizationMethod::kIterativeAuthalic) {
    // CGAL 5.5's iterative authalic parameterizer prints every iteration to std::cout (DEBUG_L0 is hard-coded to
    // 1): silence it for the call. It keeps the iteration of least area distortion, so more iterations never hurt.
    SMP::Iterative_authalic_parameterizer_3<Mesh, Border> p{Border()};
    std::ostringstream sink;
    std::streambuf* cout_buf = std::cout.rdbuf(sink.rdbuf());
    try {
      err = p.parameterize(sm, bhd, uv_map, static_cast<unsigned>(iterations));
    } catch (...) {
      std::cout.rdbuf(cout_buf);
      throw;
    }
    std::cout.rdbuf(cout_buf);
  } else {
    err = SMP::parameterize(sm, SMP::Discrete_conformal_map_parameterizer_3<Mesh, Border>(), bhd, uv_map);
  }
  if (err != SMP::OK) throw InputError(std::string("parameterization failed: ") + SMP::get_error_message(err));
  MatrixX2dR uv(mesh.V.rows(), 2);
  for (int i = 0; i < mesh.V.rows(); ++i) uv.row(i) << uv_map[vid[i]].x(), uv_map[vid[i]].y();
  // CGAL's square is [0, 1]^2 already; clamp the last rounding.
  uv = uv.cwiseMax(0.0).cwiseMin(1.0);
  if (report) *report = measureParameterization(mesh, uv);
  return uv;
}

ParameterizationReport measureParameterization(const TriangleMesh& mesh, const MatrixX2dR& uv) {
  ParameterizationReport r;
  double area3 = 0.0, area2 = 0.0, l2 = 0.0;
  int positive = 0;
  std::vector<double> signed_area(mesh.F.rows());
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector2d p1 = uv.row(mesh.F(f, 0)), p2 = uv.row(mesh.F(f, 1)), p3 = uv.row(mesh.F(f, 2));
    signed_area[f] = 0.5 * ((p2 - p1).x() * (p3 - p1).y() - (p2 - p1).y() * (p3 - p1).x());
    positive += signed_area[f] > 0;
  }
  const bool majority_positive = 2 * positive >= mesh.F.rows();
  std::vector<double> gamma(mesh.F.rows(), 0.0);
  for (int f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d q1 = mesh.V.row(mesh.F(f, 0)), q2 = mesh.V.row(mesh.F(f, 1)), q3 = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector2d p1 = uv.row(mesh.F(f, 0)), p2 = uv.row(mesh.F(f, 1)), p3 = uv.row(mesh.F(f, 2));
    const double a3 = 0.5 * (q2 - q1).cross(q3 - q1).norm();
    const double A = signed_area[f];
    area3 += a3;
    area2 += std::abs(A);
    if ((A > 0) != majority_positive || std::abs(A) < 1e-300) {
      ++r.flipped_faces;
      continue;
    }
    // Sander et al. 2001: the Jacobian's columns S_s, S_t of the map from uv to 3D.
    const Eigen::Vector3d Ss = (q1 * (p2.y() - p3.y()) + q2 * (p3.y() - p1.y()) + q3 * (p1.y() - p2.y())) / (2 * A);
    const Eigen::Vector3d St = (q1 * (p3.x() - p2.x()) + q2 * (p1.x() - p3.x()) + q3 * (p2.x() - p1.x())) / (2 * A);
    const double a = Ss.dot(Ss), b = Ss.dot(St), c = St.dot(St);
    l2 += 0.5 * (a + c) * a3;
    gamma[f] = std::sqrt(0.5 * ((a + c) + std::sqrt((a - c) * (a - c) + 4 * b * b)));
  }
  // Scale uv to the mesh's area, so that an isometry measures 1.
  const double scale = area3 > 0 ? std::sqrt(area2 / area3) : 0.0;
  r.l2_stretch = area3 > 0 ? std::sqrt(l2 / area3) * scale : 0.0;
  for (double g : gamma) r.max_stretch = std::max(r.max_stretch, g * scale);
  return r;
}

}  // namespace gp
