#pragma once
// FNV-1a (64 bit): a short, order-sensitive fingerprint of bytes, for naming and matching files (a model's garment
// topology, an evaluation sequence's settings), not for security.

#include <cstdint>
#include <string>

namespace gp {

class Fnv1a {
 public:
  void byte(unsigned char b) { h_ = (h_ ^ b) * 1099511628211ull; }
  /// The 8 bytes of v, low byte first (the same on any machine).
  void u64(uint64_t v) {
    for (int b = 0; b < 8; ++b) byte(static_cast<unsigned char>((v >> (8 * b)) & 0xff));
  }
  void text(const std::string& s) {
    for (const char c : s) byte(static_cast<unsigned char>(c));
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 1469598103934665603ull;
};

}  // namespace gp
