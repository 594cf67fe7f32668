// The data the cache's stages pass to one another, in the order the stages
// run (ambient_cache.cpp draws that order). Each stage's header says which of
// these it reads and which it writes; the orchestrator owns them all.
//
//   records.h      chooses Records (which points are computed in full and read by others)
//   gather.h       CornerUses and new Buffers: the corners each computed point blends
//   near_field.h   NearFields of the computed points; hidden corners' weights zeroed
//   buffers.h      traces the Buffers' cells the computed points need
//   evaluate.h     PointResults of the computed points; records' visibility kept
//   sharing.h      Sharing: the other points interpolate the records
//   smoothing.h    the second, wider gather over PointResults
//   fallback.h     Monte Carlo for the points no corner serves
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace aobox {

// A set of points, one flag per point: which points a stage works on.
using PointSelection = std::vector<uint8_t>;

// One corner a point blends: its buffer and the tent weight of the box it
// was gathered through.
struct CornerUse {
  uint64_t key;    // lattice key while gathering, then the buffer's index
  float weight;    // tent weight of the gathering box; 0 when the corner is hidden from the point
  uint32_t depth;  // depth of the (deepest) box through which it was gathered
};

// Per point, the corners it blends (compressed rows: point p's are
// uses[offsets[p]] .. uses[offsets[p + 1]]).
struct CornerUses {
  std::vector<uint32_t> offsets;
  std::vector<CornerUse> uses;
};

// One occlusion buffer: a cube map of cells at an octree corner.
struct Buffer {
  Vec3f position;
  float t_start = 0;   // rays start here: rho x the smallest box using the corner when it was made
  float t_far = INFINITY;
  bool inside = false;  // inside a closed solid: read by no one
};

// Every buffer made so far and what has been traced of it. Per buffer: cells
// some of whose rays escaped (open_bits), cells traced (traced_bits), per
// cell how many of its rays escaped (open_rays); with a maximum distance,
// every ray's hit offset from the corner (D is applied from the reading
// point), from hit_base[buffer].
struct BufferStore {
  // hit_base of a buffer whose rays would start beyond t_far: nothing it could
  // hit lies within D of a point that reads it, so it is open everywhere,
  // untraced and without storage (with rho = 12 and a short D, most buffers).
  static constexpr size_t kNoHits = SIZE_MAX;

  std::vector<uint64_t> keys;  // lattice key of each buffer
  std::vector<Buffer> buffers;
  std::vector<uint64_t> open_bits, traced_bits;  // W words a buffer
  std::vector<uint8_t> open_rays;                // cell_count a buffer
  std::vector<uint8_t> inside_decided;           // the inside-a-solid test has run
  std::vector<Vec3f> hit_offset;
  std::vector<size_t> hit_base;

  size_t size() const { return buffers.size(); }
  static bool reaches_nothing(const Buffer& buf) { return !(buf.t_start < buf.t_far); }
};

// The near fields of the points that trace them (records and points
// computed alone, about a tenth of all): W words per traced point from
// word(p). Slots are given as passes pick points, so the other points' masks
// are never allocated (260 MB on the 1.7 M mesh, and memory is slow to touch
// the first time: docs/performance.md).
struct NearFields {
  std::vector<uint32_t> slot;          // per point, UINT32_MAX: no near field
  uint32_t traced = 0;                 // slots given
  std::vector<uint64_t> blocked;       // near rays that hit
  std::vector<uint64_t> hemisphere;    // cells with n.F > 0
  std::vector<uint8_t> empty;          // per point: the box test found nothing above its horizon
  std::vector<float> radius;           // per traced point: its near radius (near_field.h)
  // Harmonic mean distance to the geometry around each traced point within
  // its near radius (irradiance caching's validity radius; a ray that
  // reaches the radius counts as a hit there).
  std::vector<float> harmonic_distance;
  int words = 0;

  size_t word(size_t p) const { return size_t(slot[p]) * size_t(words); }
};

// A record's visibility per cell, in 254ths; this marks a cell outside its hemisphere.
constexpr uint8_t kNotInHemisphere = 255;

// Records: points computed in full first and read by the points around them.
struct Records {
  PointSelection is_record;            // a record of any level so far
  std::vector<uint32_t> slot;          // per point, UINT32_MAX: not a record
  uint32_t count = 0;
  // Per record slot, cell_count bytes: the record's visibility per cell
  // (0..254, or kNotInHemisphere), which a point interpolating it evaluates
  // with its own normal. 600 bytes a record at R = 10.
  std::vector<uint8_t> visibility;
  // Per point (set for records): the cosine-weighted fraction of the
  // hemisphere its near field leaves open, its near radius, how fast its
  // normal turns (radians per unit length) and how far it is read.
  std::vector<float> open, radius, turn_rate, reach;
};

// The points that interpolate the records around them.
struct Sharing {
  PointSelection shared;
  std::vector<float> value, open, radius;  // interpolated accessibility, near-open fraction, records' near radius
};

// The bake's output per point, and the points left to the Monte Carlo fallback.
struct PointResults {
  std::vector<float> value;
  PointSelection needs_fallback;
};

// Counters the parallel stages add to (CacheStats reads them at the end).
struct CacheCounters {
  std::atomic<uint64_t> rays_near{0};     // near-field rays, harmonic-distance rays and sharing probes
  std::atomic<uint64_t> rays_segment{0};  // point -> corner tests
  std::atomic<uint64_t> near_empty{0};    // points whose near field the box test found empty
  std::atomic<uint64_t> box_tests{0};     // near-field box tests
  std::atomic<uint64_t> cells_traced{0};
  std::atomic<uint64_t> rays_buffer{0};
  std::atomic<uint64_t> buffers_inside{0};
};

}  // namespace aobox
