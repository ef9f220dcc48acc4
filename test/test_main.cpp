#include <sys/stat.h>

#include <map>

#include <gtest/gtest.h>

#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "test_util.h"

namespace gp_test {

std::string sourcePath(const std::string& relative) { return std::string(GP_SOURCE_DIR) + "/" + relative; }

std::shared_ptr<const gp::BodyModel> mannequin() {
  static const auto model = std::make_shared<const gp::BodyModel>(gp::loadBodyModel(sourcePath("models/mannequin.h5")));
  return model;
}

const gp::TriangleMesh& garment(const std::string& name) {
  static std::map<std::string, gp::TriangleMesh> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, gp::loadMesh(sourcePath("models/" + name + ".obj"))).first;
  return it->second;
}

std::string tmpPath(const std::string& name) {
  ::mkdir(GP_TEST_TMP, 0755);
  return std::string(GP_TEST_TMP) + "/" + name;
}

}  // namespace gp_test

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
