// Morton (Z-order) codes: interleaving three 21-bit integers into 63 bits, so
// that sorting by code keeps points that are close in space close in order.
#pragma once

#include <cstdint>

namespace aobox {

// Spreads the low 21 bits of x so that bit i lands at bit 3i.
inline uint64_t spread_bits3(uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

inline uint64_t morton3(uint32_t x, uint32_t y, uint32_t z) {
  return spread_bits3(x) | spread_bits3(y) << 1 | spread_bits3(z) << 2;
}

// The inverse of spread_bits3: gathers bits 0, 3, 6, ... into the low 21 bits.
inline uint32_t compact_bits3(uint64_t x) {
  x &= 0x1249249249249249ull;
  x = (x | x >> 2) & 0x10c30c30c30c30c3ull;
  x = (x | x >> 4) & 0x100f00f00f00f00full;
  x = (x | x >> 8) & 0x1f0000ff0000ffull;
  x = (x | x >> 16) & 0x1f00000000ffffull;
  x = (x | x >> 32) & 0x1fffff;
  return uint32_t(x);
}

}  // namespace aobox
