// Lightmaps as OpenEXR files (the one OpenEXR adapter: lightmap_exr.cpp).
#pragma once

#include <string>

#include "output/lightmap.h"

namespace aobox {

struct ExrWriteOptions {
  bool half = false;              // Y as 16-bit half instead of 32-bit float
  bool coverage = false;          // add channel A: 1 on covered texels, 0 on padded and empty ones, and
                                  // channel `inside` (half): 1 on the covered texels the inside test
                                  // marked and filled from neighbours, 0 elsewhere
  LightmapAttributes attributes;  // written as string header attributes (name, value)
};

// One channel Y (accessibility), ZIP compressed, scan lines from the top row.
// Written to a temporary file, closed, then renamed onto `path`. Throws
// aobox::Error (io when it cannot be written, internal on a library failure).
void write_lightmap_exr(const std::string& path, const Lightmap& map, const ExrWriteOptions& options);

// What read_lightmap_exr gives back.
struct ExrLightmap {
  Lightmap map;                   // the value (below); state baked where A > 0.5 (or everywhere without A), else
                                  // empty, and filled where the `inside` channel is > 0.5
  bool has_coverage = false;      // the file has an A channel
  bool has_inside_marks = false;  // the file has aobox's `inside` channel
  bool half = false;              // the value's channel(s) were stored as half
  std::string value_source;       // which channel gave the value: "Y", "R" (R, or R = G = B on every texel),
                                  // or "luminance" (Rec. 709 of R, G, B: the channels differ somewhere)
  LightmapAttributes attributes;  // every string attribute of the header
};

// Reads an EXR lightmap: Y when there is one (aobox's own), else R, G, B as
// other bakers write them (Blender: RGBA); only R (or only G or B) is taken
// as it is. Coverage from A. Throws aobox::Error (io: missing/unreadable;
// invalid_input: not an EXR, or neither Y nor R, G, B).
ExrLightmap read_lightmap_exr(const std::string& path);

}  // namespace aobox
