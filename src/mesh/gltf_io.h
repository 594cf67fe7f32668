// glTF 2.0 (.gltf with external or embedded buffers, .glb) in and out
// (docs/gltf.md). Implemented by the tinygltf adapter, mesh_io_gltf.cpp; no
// tinygltf type appears here.
//
// Reading flattens the default scene: every primitive of every node that has
// a mesh, in depth-first node order, with the node's world transform applied
// (matrix or TRS, nested; normals by the inverse transpose; the winding of a
// mirroring transform reversed so that faces keep facing out). Primitive
// instance i owns the vertices [first_vertex[i], first_vertex[i] + its
// POSITION count) of the flattened mesh: all of its accessor's vertices,
// used or not, so that values map back one to one.
//
// Writing re-reads the input and writes the same scene with the bake added;
// everything else is kept (materials, UVs, nodes, extensions). Buffers are
// merged into one: the .glb's binary chunk, or a data: URI in a .gltf, so
// the output is one file. External images keep their URI.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

// UV set choice for read_gltf_mesh: TEXCOORD_1 when the file has it, else
// TEXCOORD_0 (what a lightmap bake asks for: TEXCOORD_1 is where engines
// keep lightmap UVs).
constexpr int kUvSetPreferSecond = -1;

// True for .gltf and .glb (by suffix).
bool is_gltf_path(const std::string& path);

// Reads `path` as read_mesh does, with the UVs of TEXCOORD_`uv_set` (0, 1 or
// kUvSetPreferSecond) in Mesh::texcoords and the set in Mesh::uv_set.
// Throws aobox::Error: io when the file or a buffer file it names cannot be
// read; invalid_input for content that cannot be parsed, accessors outside
// their buffers, a mode other than triangles (strips, fans), a data: URI that
// does not decode, a scene without triangles, and --uv-set 1 without TEXCOORD_1.
Mesh read_gltf_mesh(const std::string& path, int uv_set);

// The per-vertex float attribute `attribute` (e.g. "_AO") of every primitive
// instance, in the flattened mesh's vertex order; `mesh` receives the
// flattened mesh. Throws as read_gltf_mesh, and invalid_input naming the
// file when a primitive lacks the attribute.
std::vector<float> read_gltf_vertex_attribute(const std::string& path, const std::string& attribute, Mesh& mesh);

// What a writer chose, one sentence each, for the log.
using GltfWriteNotes = std::vector<std::string>;

// Writes `input`'s scene to `output` (.gltf or .glb) with, on every primitive,
// COLOR_0 (the accessibility as linear grey RGB, float, as glTF colours are
// linear) and _AO (the float value). `accessibility` has one value per vertex
// of read_gltf_mesh(input). A mesh used by several nodes is copied for each
// further node, so that every instance carries its own values. Written
// through AtomicOutputFile. Throws aobox::Error.
GltfWriteNotes write_gltf_vertex_bake(const std::string& input, const std::string& output,
                                      const std::vector<float>& accessibility);

// Writes `input`'s scene to `output` with the PNG `png` embedded as a new
// image and texture, set as every baked primitive's material's
// occlusionTexture with texCoord `uv_set`. An existing occlusion texture
// (often packed with roughness and metallic) is left untouched in the file;
// primitives without a material get a new default material. Throws as above.
GltfWriteNotes write_gltf_occlusion_map(const std::string& input, const std::string& output,
                                        const std::vector<uint8_t>& png, int uv_set);

}  // namespace aobox
