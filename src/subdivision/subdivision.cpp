// The library-free part of subdivision: names, the automatic scheme, the face
// count prediction and the checks made before OpenSubdiv allocates anything.
#include "subdivision/subdivision.h"

#include <limits>

#include "core/error.h"

namespace aobox {

namespace {

std::string prefixed(const std::string& source_name, const std::string& message) {
  return source_name.empty() ? message : source_name + ": " + message;
}

// a * b, saturating at UINT64_MAX instead of wrapping.
uint64_t saturating_multiply(uint64_t a, uint64_t b) {
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a) return std::numeric_limits<uint64_t>::max();
  return a * b;
}

size_t non_triangle_faces(const Mesh& mesh) {
  size_t n = 0;
  for (size_t f = 0; f < mesh.face_count(); ++f) n += mesh.face_size(f) != 3;
  return n;
}

}  // namespace

const char* to_string(SubdivisionScheme scheme) {
  switch (scheme) {
    case SubdivisionScheme::automatic:
      return "auto";
    case SubdivisionScheme::loop:
      return "loop";
    case SubdivisionScheme::catmark:
      return "catmark";
    case SubdivisionScheme::bilinear:
      return "bilinear";
  }
  return "unknown";
}

const char* to_string(SubdivisionBoundary boundary) {
  switch (boundary) {
    case SubdivisionBoundary::edge:
      return "edge";
    case SubdivisionBoundary::corner:
      return "corner";
    case SubdivisionBoundary::none:
      return "none";
  }
  return "unknown";
}

SubdivisionScheme parse_subdivision_scheme(const std::string& name) {
  for (SubdivisionScheme s :
       {SubdivisionScheme::automatic, SubdivisionScheme::loop, SubdivisionScheme::catmark, SubdivisionScheme::bilinear})
    if (name == to_string(s)) return s;
  throw Error(ErrorCode::usage, "unknown subdivision scheme '" + name + "' (auto, loop, catmark or bilinear)");
}

SubdivisionBoundary parse_subdivision_boundary(const std::string& name) {
  for (SubdivisionBoundary b : {SubdivisionBoundary::edge, SubdivisionBoundary::corner, SubdivisionBoundary::none})
    if (name == to_string(b)) return b;
  throw Error(ErrorCode::usage, "unknown subdivision boundary '" + name + "' (edge, corner or none)");
}

SubdivisionScheme resolve_scheme(const Mesh& mesh, SubdivisionScheme scheme) {
  if (scheme != SubdivisionScheme::automatic) return scheme;
  return non_triangle_faces(mesh) == 0 ? SubdivisionScheme::loop : SubdivisionScheme::catmark;
}

uint64_t predicted_face_count(const Mesh& mesh, SubdivisionScheme scheme, int levels) {
  scheme = resolve_scheme(mesh, scheme);
  if (levels <= 0) return mesh.face_count();
  // Loop splits each triangle into 4; the quad-splitting schemes first make one
  // quad per corner of every face, then split each quad into 4.
  uint64_t faces = scheme == SubdivisionScheme::loop ? saturating_multiply(mesh.face_count(), 4) : mesh.corner_count();
  for (int level = 2; level <= levels; ++level) faces = saturating_multiply(faces, 4);
  return faces;
}

void check_subdivision(const Mesh& mesh, const SubdivisionOptions& options, const std::string& source_name) {
  if (options.levels < 0 || options.levels > kMaxSubdivisionLevels)
    throw Error(ErrorCode::usage, "subdivision levels must be 0.." + std::to_string(kMaxSubdivisionLevels) +
                                      " (each level multiplies the face count by about 4), got " +
                                      std::to_string(options.levels));
  if (options.max_faces < 1 || options.max_faces > kMaxSubdividedFacesCeiling)
    throw Error(ErrorCode::usage, "the subdivision face limit must be 1.." +
                                      std::to_string(kMaxSubdividedFacesCeiling) + " (32-bit corner indices), got " +
                                      std::to_string(options.max_faces));
  if (options.levels == 0) return;

  if (mesh.face_offsets.empty() || mesh.face_offsets.front() != 0 || mesh.face_offsets.back() != mesh.corner_count())
    throw Error(ErrorCode::internal, "subdivide: malformed face offsets");
  if (mesh.face_count() == 0) throw Error(ErrorCode::invalid_input, prefixed(source_name, "has no faces to subdivide"));
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    if (mesh.face_offsets[f + 1] < mesh.face_offsets[f] + 3)
      throw Error(ErrorCode::invalid_input,
                  prefixed(source_name, "face " + std::to_string(f) + " has fewer than 3 corners"));
  }
  for (size_t c = 0; c < mesh.corner_count(); ++c) {
    if (mesh.face_vertices[c] >= mesh.vertex_count())
      throw Error(ErrorCode::invalid_input,
                  prefixed(source_name, "a face refers to vertex " + std::to_string(mesh.face_vertices[c]) +
                                            ", but the mesh has " + std::to_string(mesh.vertex_count()) + " vertices"));
  }
  if (mesh.has_texcoords()) {
    if (mesh.corner_texcoord.size() != mesh.corner_count())
      throw Error(ErrorCode::internal, "subdivide: one texture coordinate index per corner expected");
    for (int32_t t : mesh.corner_texcoord)
      if (t < -1 || (t >= 0 && size_t(t) >= mesh.texcoords.size()))
        throw Error(ErrorCode::invalid_input, prefixed(source_name, "texture coordinate index out of range"));
  }

  SubdivisionScheme scheme = resolve_scheme(mesh, options.scheme);
  if (scheme == SubdivisionScheme::loop) {
    if (size_t n = non_triangle_faces(mesh))
      throw Error(ErrorCode::usage,
                  prefixed(source_name, "Loop subdivision needs an all-triangle mesh, but " + std::to_string(n) +
                                            " of " + std::to_string(mesh.face_count()) +
                                            " faces have more than 3 corners; use --scheme catmark or bilinear"));
  }
  uint64_t faces = predicted_face_count(mesh, scheme, options.levels);
  if (faces > options.max_faces) {
    std::string count = faces == std::numeric_limits<uint64_t>::max() ? "more than 1.8e19" : std::to_string(faces);
    throw Error(
        ErrorCode::usage,
        prefixed(source_name,
                 std::to_string(options.levels) + " levels of " + to_string(scheme) + " subdivision would make " +
                     count + " faces (from " + std::to_string(mesh.face_count()) + "), above the limit of " +
                     std::to_string(options.max_faces) + " faces; use fewer levels or raise the limit (--max-faces)"));
  }
}

}  // namespace aobox
