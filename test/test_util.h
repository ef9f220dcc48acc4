#pragma once
// Shared fixtures for the core tests: the shipped mannequin and garments, and a scratch directory.

#include <memory>
#include <string>

#include "garment_prediction/core/body/smpl_body.h"
#include "garment_prediction/core/mesh/triangle_mesh.h"

namespace gp_test {

/// The shipped mannequin (models/mannequin.h5), loaded once.
std::shared_ptr<const gp::BodyModel> mannequin();

/// A shipped garment (models/<name>.obj), loaded once per name.
const gp::TriangleMesh& garment(const std::string& name);

/// A path in the test scratch directory (created on first use).
std::string tmpPath(const std::string& name);

std::string sourcePath(const std::string& relative);

}  // namespace gp_test
