// libFuzzer target: bytes as an OBJ, PLY or OFF file (the first byte picks which) through gp::loadMesh. Anything
// but a gp::Error escaping, a crash, a sanitizer report or a huge allocation is a finding.

#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "garment_prediction/core/mesh/mesh_io.h"
#include "garment_prediction/core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  static const char* kExtensions[] = {".obj", ".ply", ".off"};
  const std::string path = gp_fuzz::writeInput(kExtensions[data[0] % 3], data + 1, size - 1);
  try {
    gp::loadMesh(path);
  } catch (const gp::Error&) {
  }
  return 0;
}
