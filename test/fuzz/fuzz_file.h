#pragma once
// The loaders read paths: each fuzz input is written to one scratch file per process and extension.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace gp_fuzz {

inline std::string writeInput(const std::string& extension, const uint8_t* data, size_t size) {
  const std::string path = "/tmp/gp_fuzz_" + std::to_string(::getpid()) + extension;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace gp_fuzz
