// The poster's image-plane gather done in texel space, for lightmaps: the
// adaptive texel interpolation of lightmappers (ands/lightmapper). Texels on
// a coarse lattice (every `step`-th texel in x and y) are computed; a square
// cell of the lattice whose four corner texels are computed, lie on one
// smooth patch with the texels inside it (close in 3D, facing the same way)
// and agree within `spread` fills its texels by bilinear interpolation;
// every other cell is split in four and its new lattice texels computed, down
// to single texels. Flat, open walls cost a texel in step^2; shadow edges,
// creases and chart borders are computed texel by texel.
//
// Computed texels are traced by the Monte Carlo baker at `rays` rays, seeded
// by their sample index, so a computed texel reads exactly what `aobox bake
// --method mc --rays K` gives it.
//
// Reads: the scene, the lightmap's texel grid and its samples.
// Writes: one value per sample (the samples of an interpolated texel all
// get its value).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "core/progress.h"
#include "distribute/work_share.h"
#include "points/sample_points.h"
#include "tracing/scene.h"

namespace aobox {

struct TexelGatherOptions {
  int step = 8;               // lattice spacing of the first computed texels (a power of 2)
  float spread = 0.1f;        // a cell interpolates when its corners' values differ by at most this
  float normal_degrees = 15;  // ... its texels face within this angle of each corner's normal
  float reach = 2.0f;         // ... and lie within this x their texel distance x footprint of each corner, in 3D
  uint32_t rays = 128;        // Monte Carlo rays per computed sample
  uint64_t seed = 0;
  float max_distance = INFINITY;
  // MPI ranks split every pass's computed texels and exchange them; a farm
  // shard computes the final pass only for its range of the covered texels
  // (the values it holds). Null: one process.
  const WorkShare* share = nullptr;
};

struct TexelGatherStats {
  uint64_t texels = 0;  // texels baked (covered, not inside geometry)
  uint64_t texels_computed = 0;
  uint64_t texels_interpolated = 0;
  uint64_t texels_probed = 0;    // border texels estimated from their neighbours and probed (either outcome)
  uint64_t texels_on_lines = 0;  // texels estimated along a line (texel_lines.h) and probed (either outcome)
  uint64_t rays = 0;
  std::vector<uint64_t> computed_per_step;  // texels computed at step, step/2, ..., 1
  // Covered texels (g) the inside test found inside geometry, ascending.
  std::vector<uint32_t> inside;
};

// What TexelGrid::inside_test says of each texel it is given.
struct InsideTestResult {
  std::vector<uint8_t> inside;  // 1: inside geometry
  std::vector<uint16_t> rays;   // rays traced
};

// The lightmap's covered texels as the gather sees them.
struct TexelGrid {
  int width = 0, height = 0;
  const std::vector<uint32_t>* texels = nullptr;  // covered texel g -> image index y * width + x
  const std::vector<int32_t>* slot = nullptr;     // image index -> g, or -1
  const std::vector<uint8_t>* inside = nullptr;   // per g: inside geometry, not baked
  size_t samples_per_texel = 1;                   // the samples of baked texel g are consecutive, in g order
  const std::vector<uint32_t>* chart = nullptr;   // per g: its chart (small charts interpolate smaller cells)
  // When set, the texels to compute are tested with it (covered texel
  // indices g in; out, per texel, 1 = inside geometry and the rays it
  // traced): on the first lattice and near a texel found inside before
  // their bake, the others after it when they read dark. No cell reads a
  // texel found inside.
  std::function<InsideTestResult(const std::vector<uint32_t>&)> inside_test;
};

std::vector<float> bake_texels_adaptively(const TracedScene& scene, const TexelGrid& grid, const SamplePoints& points,
                                          const TexelGatherOptions& options, const ProgressCallback& progress = {},
                                          TexelGatherStats* stats = nullptr);

}  // namespace aobox
