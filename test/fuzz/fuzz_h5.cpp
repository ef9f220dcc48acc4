// libFuzzer target: bytes as an HDF5 file through the body-model and sequence readers (both on H5Reader).

#include <cstdint>
#include <string>

#include "fuzz_file.h"
#include "garment_prediction/core/body/body_model.h"
#include "garment_prediction/core/physics/cloth_sequence.h"
#include "garment_prediction/core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = gp_fuzz::writeInput(".h5", data, size);
  try {
    gp::loadBodyModel(path);
  } catch (const gp::Error&) {
  }
  try {
    gp::loadSequence(path);
  } catch (const gp::Error&) {
  }
  return 0;
}
