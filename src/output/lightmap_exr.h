// Lightmaps as OpenEXR files (the one OpenEXR adapter: lightmap_exr.cpp).
#pragma once

#include <string>

#include "output/lightmap.h"

namespace aobox {

struct ExrWriteOptions {
  bool half = false;              // Y as 16-bit half instead of 32-bit float
  bool coverage = false;          // add channel A: 1 on covered texels, 0 on padded and empty ones
  LightmapAttributes attributes;  // written as string header attributes (name, value)
};

// One channel Y (accessibility), ZIP compressed, scan lines from the top row.
// Written to a temporary file, closed, then renamed onto `path`. Throws
// aobox::Error (io when it cannot be written, internal on a library failure).
void write_lightmap_exr(const std::string& path, const Lightmap& map, const ExrWriteOptions& options);

// What read_lightmap_exr gives back.
struct ExrLightmap {
  Lightmap map;                   // value from Y; state baked where A > 0.5 (or everywhere without A), else empty
  bool has_coverage = false;      // the file has an A channel
  bool half = false;              // Y was stored as half
  LightmapAttributes attributes;  // every string attribute of the header
};

// Reads Y (and A) of an EXR. Throws aobox::Error (io: missing/unreadable;
// invalid_input: not an EXR or no Y channel).
ExrLightmap read_lightmap_exr(const std::string& path);

}  // namespace aobox
