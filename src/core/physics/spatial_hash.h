#pragma once
// Internal to the cloth's self-contact and crossing searches (self_contact.h, edge_face_crossings.h): a uniform
// grid's cell, by its integer coordinates, hashed into one of mask + 1 buckets (mask + 1 a power of two).

#include <array>
#include <cstdint>

namespace gp {

using GridCell = std::array<std::int64_t, 3>;

inline std::uint32_t cellBucket(const GridCell& c, std::uint32_t mask) {
  std::uint64_t k = static_cast<std::uint64_t>(c[0]) * 73856093u ^ static_cast<std::uint64_t>(c[1]) * 19349663u ^
                    static_cast<std::uint64_t>(c[2]) * 83492791u;
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return static_cast<std::uint32_t>(k) & mask;
}

}  // namespace gp
