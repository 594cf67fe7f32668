// The cube-map direction cells shared by occlusion buffers and by each
// point's near field: 6 faces x R x R cells, with each cell's exact solid
// angle and vector form factor (the integral of w over the cell). Cube-map
// cell edges are great-circle arcs, so both have closed forms.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace aobox {

class CubeCells {
 public:
  explicit CubeCells(int resolution);  // R cells per face edge, 1..16

  int resolution() const { return res_; }
  int count() const { return 6 * res_ * res_; }
  int words() const { return (count() + 63) / 64; }  // uint64 words of a cell bitmask

  // Cell index = (face * R + j) * R + i.
  const Vec3f& form_factor(int cell) const { return form_factor_[size_t(cell)]; }
  float solid_angle(int cell) const { return solid_angle_[size_t(cell)]; }
  const Vec3f& centre(int cell) const { return centre_[size_t(cell)]; }

  // Unit direction through the point (i + a, j + b) / R of the cell's face
  // square, a and b in [0, 1): a jittered ray direction inside the cell.
  Vec3f direction(int cell, float a, float b) const { return block_direction(cell, 1, a, b); }
  // Same for a block of `span` x `span` cells whose lower corner is `cell`.
  // Inline: this runs once per ray of the cache (3% of a bake as a call).
  // Face and position come from tables: three integer divisions per call
  // showed in its profile.
  Vec3f block_direction(int cell, int span, float a, float b) const {
    const CellIndex& index = index_[size_t(cell)];
    float u = -1.0f + 2.0f * (float(index.i) + a * float(span)) / float(res_);
    float v = -1.0f + 2.0f * (float(index.j) + b * float(span)) / float(res_);
    return normalize_or_zero(face_point(index.face, u, v));
  }
  // The cell a direction (not necessarily unit, not zero) passes through.
  int cell_of(const Vec3f& d) const;
  // The cell of block_direction(cell, span, a, b), without the direction.
  int cell_in_block(int cell, int span, float a, float b) const {
    return cell + std::min(span - 1, int(b * float(span))) * res_ + std::min(span - 1, int(a * float(span)));
  }

  // Bitmask of the cells with n . F_k > 0: the only cells a point with normal
  // n ever reads (the buffer cells it may need).
  void hemisphere_mask(const Vec3f& n, uint64_t* mask) const;

 private:
  Vec3f face_point(int face, float u, float v) const {
    int axis = face >> 1;
    Vec3f d;
    d[axis] = (face & 1) ? -1.0f : 1.0f;
    d[(axis + 1) % 3] = u;
    d[(axis + 2) % 3] = v;
    return d;
  }
  int res_;
  std::vector<Vec3f> form_factor_, centre_;
  std::vector<float> solid_angle_;
  struct CellIndex {
    uint8_t face, i, j;  // cell = (face * R + j) * R + i
  };
  std::vector<CellIndex> index_;
};

inline bool test_bit(const uint64_t* mask, int bit) { return (mask[bit >> 6] >> (bit & 63)) & 1u; }
inline void set_bit(uint64_t* mask, int bit) { mask[bit >> 6] |= uint64_t(1) << (bit & 63); }

}  // namespace aobox
