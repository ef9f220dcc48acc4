// libFuzzer target: bytes as a BVH file through gp::loadBvh.

#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "garment_prediction/core/motion/bvh_clip.h"
#include "garment_prediction/core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = gp_fuzz::writeInput(".bvh", data, size);
  try {
    gp::loadBvh(path);
  } catch (const gp::Error&) {
  }
  return 0;
}
