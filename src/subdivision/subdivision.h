// Uniform subdivision of a mesh before baking (OpenSubdiv Far behind
// subdivision_opensubdiv.cpp; no OpenSubdiv type appears here).
//
// Loop (triangles only), Catmull-Clark (any polygons; the first level turns
// every n-gon into n quads) or bilinear (splits like Catmull-Clark, positions
// stay on the original faces). UVs are carried as face-varying data, linear at
// chart boundaries, so a lightmap layout stays usable. With `limit` the output
// vertices are moved onto the limit surface and carry limit normals in
// Mesh::file_normals; without it file_normals is empty and normals come from
// the refined faces like for any mesh. See docs/subdivision.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

enum class SubdivisionScheme { automatic, loop, catmark, bilinear };
// How boundary (open) edges and corners refine.
//   edge:   boundary edges are sharp curves, corners (valence-2 boundary vertices) are smoothed
//   corner: boundary edges sharp and corners pinned in place (the default: floors and walls keep their extent)
//   none:   faces at the boundary are not part of the surface (OpenSubdiv's holes) and are dropped
enum class SubdivisionBoundary { edge, corner, none };

const char* to_string(SubdivisionScheme scheme);      // "auto", "loop", "catmark", "bilinear"
const char* to_string(SubdivisionBoundary boundary);  // "edge", "corner", "none"
// Throw aobox::Error (usage) on an unknown name.
SubdivisionScheme parse_subdivision_scheme(const std::string& name);
SubdivisionBoundary parse_subdivision_boundary(const std::string& name);

// Each level multiplies the face count by about 4, so 8 levels turn one face
// into 65 536; more than that is always a mistake rather than a mesh.
constexpr int kMaxSubdivisionLevels = 8;
// Default face limit of the refined mesh. The measured peak memory of the
// subdivision step is 155 (Loop) to 385 (Catmull-Clark with limit) bytes per
// refined face (docs/subdivision.md), so 50 M faces take 8 to 19 GB before
// the bake builds its scene.
constexpr uint64_t kDefaultMaxSubdividedFaces = 50'000'000;
// Hard ceiling for max_faces: aobox::Mesh and OpenSubdiv index corners with
// 32-bit integers, and a quad mesh has 4 corners per face (2^31 / 4 > 500 M).
constexpr uint64_t kMaxSubdividedFacesCeiling = 500'000'000;

struct SubdivisionOptions {
  int levels = 0;  // 0 = off
  SubdivisionScheme scheme = SubdivisionScheme::automatic;
  SubdivisionBoundary boundary = SubdivisionBoundary::corner;
  bool limit = false;                               // move vertices onto the limit surface, store limit normals
  uint64_t max_faces = kDefaultMaxSubdividedFaces;  // refuse (before allocating) above this
};

struct SubdivisionLevelStats {
  int level = 0;
  size_t faces = 0;
  size_t vertices = 0;
  double seconds = 0;  // interpolating this level's positions and UVs (topology: SubdivisionStats)
  size_t bytes = 0;    // estimate: OpenSubdiv's topology of this level plus its vertex and UV data
};

struct SubdivisionStats {
  SubdivisionScheme scheme = SubdivisionScheme::automatic;  // as resolved (never automatic after a run)
  std::vector<SubdivisionLevelStats> levels;                // 1 .. options.levels
  double topology_seconds = 0;  // OpenSubdiv's factory and RefineUniform (all levels at once)
  double limit_seconds = 0;     // limit positions and normals (0 without --limit)
  double output_seconds = 0;    // copying the last level into the output mesh
  double total_seconds = 0;
  size_t peak_bytes = 0;              // estimate: every level held by the refiner plus the largest later stage
  size_t limit_normal_fallbacks = 0;  // limit normals unusable or against the faces; face normals used
  std::vector<std::string> warnings;  // OpenSubdiv's warnings, verbatim
};

// Loop when every face is a triangle, Catmull-Clark otherwise; an explicit
// scheme is returned unchanged.
SubdivisionScheme resolve_scheme(const Mesh& mesh, SubdivisionScheme scheme);

// Faces after `levels` uniform levels of `scheme` (resolved), computed from the
// counts alone: Loop multiplies by 4; Catmull-Clark and bilinear first give one
// quad per face corner, then multiply by 4. Saturates at UINT64_MAX.
uint64_t predicted_face_count(const Mesh& mesh, SubdivisionScheme scheme, int levels);

// The checks subdivide() makes before it allocates anything; throws what it
// would throw for them (see below).
void check_subdivision(const Mesh& mesh, const SubdivisionOptions& options, const std::string& source_name = {});

// Refines `mesh`. Throws aobox::Error:
//   usage: levels outside 0..kMaxSubdivisionLevels, max_faces outside
//          1..kMaxSubdividedFacesCeiling, Loop on a mesh with non-triangles, or
//          a predicted face count above max_faces (checked before allocating);
//   invalid_input: face indices out of range, or topology OpenSubdiv rejects
//          (its own message is passed on).
// `source_name` (usually the input path) prefixes mesh-related messages.
// levels == 0 returns the mesh unchanged.
Mesh subdivide(const Mesh& mesh, const SubdivisionOptions& options, SubdivisionStats* stats = nullptr,
               const std::string& source_name = {});

}  // namespace aobox
