// The oriented points a bake computes accessibility for, with the mesh
// neighbourhood and local spacing the cache needs. Vertex bakes make one
// point per mesh vertex; lightmap bakes one per texel sample.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "mesh/mesh.h"
#include "mesh/mesh_adjacency.h"
#include "tracing/scene.h"

namespace aobox {

struct SamplePoints {
  std::vector<Vec3f> position;  // scene-local frame (SceneFrame)
  std::vector<Vec3f> normal;    // unit length, or zero when the point has none
  // Mesh neighbourhood (CSR): neighbours of i are neighbors[neighbor_offsets[i] .. neighbor_offsets[i+1]).
  std::vector<uint32_t> neighbor_offsets{0};
  std::vector<uint32_t> neighbors;
  std::vector<float> spacing;   // local point spacing h, scene units (mean incident edge length)

  size_t size() const { return position.size(); }
};

// One point per vertex: its position, its normal, its one-ring, and the mean
// length of its incident edges (0 for an isolated vertex).
SamplePoints vertex_points(const Mesh& mesh, const std::vector<Vec3f>& normals, const SceneFrame& frame);
// The same with the one-rings given: vertex_rings(mesh), e.g. from check_mesh.
SamplePoints vertex_points(const Mesh& mesh, const std::vector<Vec3f>& normals, const SceneFrame& frame,
                           VertexRings rings);

}  // namespace aobox
