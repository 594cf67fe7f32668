// PLY and OBJ writers for meshes, baked or plain. Hand-written because OpenMesh's writers
// need a halfedge PolyMesh (which alters non-manifold input) and its OBJ writer
// refuses vertex colours; the files are read back with OpenMesh in the tests.
#include "output/mesh_writer.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "core/error.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"

namespace aobox {

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Binary records are assembled in a buffer and handed to stdio a block at a
// time: one fwrite per scalar (each taking the FILE lock) was most of the
// time to write a large mesh.
class BinaryBlocks {
 public:
  explicit BinaryBlocks(std::FILE* f) : f_(f) {}

  template <typename T>
  void put(T value) {  // x86-64 is little-endian, as declared in the header
    if (used_ + sizeof(T) > block_.size()) {
      flush();
      block_.resize(kBlockBytes);  // on first use only: ascii files need no block
    }
    std::memcpy(block_.data() + used_, &value, sizeof(T));
    used_ += sizeof(T);
  }

  void flush() {
    if (used_ > 0) std::fwrite(block_.data(), 1, used_, f_);
    used_ = 0;
  }

 private:
  static constexpr size_t kBlockBytes = 1 << 20;
  std::FILE* f_;
  std::vector<char> block_;
  size_t used_ = 0;
};

// `ao` empty: a plain mesh (positions, normals, faces), no value and no colour.
void write_ply(std::FILE* f, const Mesh& mesh, const std::vector<Vec3f>& normals, const std::vector<float>& ao,
               const MeshWriteOptions& options) {
  const bool baked = !ao.empty();
  std::fprintf(f, "ply\nformat %s 1.0\n", options.ascii ? "ascii" : "binary_little_endian");
  if (!options.comment.empty()) std::fprintf(f, "comment %s\n", options.comment.c_str());
  std::fprintf(f,
               "element vertex %zu\nproperty float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\n%s"
               "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               mesh.vertex_count(),
               baked ? "property float ao\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n" : "",
               mesh.face_count());
  BinaryBlocks binary(f);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3d& p = mesh.positions[v];
    const Vec3f& n = normals[v];
    if (options.ascii) {
      std::fprintf(f, "%.9g %.9g %.9g %.7g %.7g %.7g", float(p.x), float(p.y), float(p.z), n.x, n.y, n.z);
    } else {
      binary.put(float(p.x)), binary.put(float(p.y)), binary.put(float(p.z));
      binary.put(n.x), binary.put(n.y), binary.put(n.z);
    }
    if (baked) {
      unsigned char g = options.linear_colours ? accessibility_to_byte(ao[v]) : accessibility_to_srgb_byte(ao[v]);
      std::array<unsigned char, 3> c =
          options.vertex_colours.empty() ? std::array<unsigned char, 3>{g, g, g} : options.vertex_colours[v];
      if (options.ascii)
        std::fprintf(f, " %.7g %u %u %u", ao[v], c[0], c[1], c[2]);
      else
        binary.put(ao[v]), binary.put(c[0]), binary.put(c[1]), binary.put(c[2]);
    }
    if (options.ascii) std::fputc('\n', f);
  }
  for (size_t face = 0; face < mesh.face_count(); ++face) {
    uint32_t begin = mesh.face_offsets[face], k = mesh.face_size(face);
    if (options.ascii) {
      std::fprintf(f, "%u", k);
      for (uint32_t c = 0; c < k; ++c) std::fprintf(f, " %u", mesh.face_vertices[begin + c]);
      std::fputc('\n', f);
    } else {
      binary.put(uint8_t(k));
      for (uint32_t c = 0; c < k; ++c) binary.put(int32_t(mesh.face_vertices[begin + c]));
    }
  }
  binary.flush();
}

void write_obj(std::FILE* f, const Mesh& mesh, const std::vector<Vec3f>& normals, const std::vector<float>& ao,
               const MeshWriteOptions& options) {
  if (!options.comment.empty()) std::fprintf(f, "# %s\n", options.comment.c_str());
  if (!ao.empty())
    std::fprintf(f, "# vertex colours: grey = ambient accessibility (1 = open), %s\n",
                 options.linear_colours ? "linear" : "sRGB-encoded");
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3d& p = mesh.positions[v];
    if (ao.empty()) {
      std::fprintf(f, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
      continue;
    }
    float g = std::fmin(1.0f, std::fmax(0.0f, ao[v]));
    if (!options.linear_colours) g = srgb_encoded(g);
    if (options.vertex_colours.empty() && options.linear_colours) {
      std::fprintf(f, "v %.17g %.17g %.17g %.6f %.6f %.6f\n", p.x, p.y, p.z, g, g, g);
    } else if (options.vertex_colours.empty()) {
      // Two more decimals than linear: decoding multiplies the rounding by
      // up to 2.3 (the slope of sRGB's decoding at 1), and `aobox compare`
      // reads the value back to 5e-7 (tests/test_metrics.cpp).
      std::fprintf(f, "v %.17g %.17g %.17g %.8f %.8f %.8f\n", p.x, p.y, p.z, g, g, g);
    } else {
      const auto& c = options.vertex_colours[v];
      std::fprintf(f, "v %.17g %.17g %.17g %.6f %.6f %.6f\n", p.x, p.y, p.z, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
    }
  }
  for (const Vec2f& t : mesh.texcoords) std::fprintf(f, "vt %.9g %.9g\n", t.u, t.v);
  for (const Vec3f& n : normals) std::fprintf(f, "vn %.7g %.7g %.7g\n", n.x, n.y, n.z);
  for (size_t face = 0; face < mesh.face_count(); ++face) {
    uint32_t begin = mesh.face_offsets[face], k = mesh.face_size(face);
    std::fputc('f', f);
    for (uint32_t c = 0; c < k; ++c) {
      uint32_t v = mesh.face_vertices[begin + c] + 1;
      int32_t t = mesh.has_texcoords() ? mesh.corner_texcoord[begin + c] : -1;
      if (t >= 0)
        std::fprintf(f, " %u/%d/%u", v, t + 1, v);
      else
        std::fprintf(f, " %u//%u", v, v);
    }
    std::fputc('\n', f);
  }
}

}  // namespace

unsigned char accessibility_to_byte(float a) {
  if (!(a > 0.0f)) return 0;
  if (a >= 1.0f) return 255;
  return (unsigned char)std::lround(a * 255.0f);
}

float srgb_encoded(float linear) {
  if (!(linear > 0.0f)) return 0.0f;
  if (linear >= 1.0f) return 1.0f;
  // IEC 61966-2-1: a linear segment below 0.0031308, then a 1/2.4 power.
  return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

unsigned char accessibility_to_srgb_byte(float a) { return accessibility_to_byte(srgb_encoded(a)); }

void check_mesh_fits_format(const std::string& path, const Mesh& mesh) {
  if (file_suffix(path) != "ply") return;
  // PLY's face lists count corners in a uchar.
  for (size_t face = 0; face < mesh.face_count(); ++face)
    if (mesh.face_size(face) > 255)
      throw file_error(ErrorCode::io, path,
                       "cannot hold the mesh: face " + std::to_string(face) + " has " +
                           std::to_string(mesh.face_size(face)) +
                           " corners, PLY faces have at most 255 (write .obj instead)");
}

namespace {

void write_any(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
               const std::vector<float>& accessibility, const MeshWriteOptions& options) {
  std::string suffix = file_suffix(path);
  if (suffix != "ply" && suffix != "obj")
    throw file_error(ErrorCode::usage, path, "unknown output format (aobox writes .ply and .obj meshes)");
  if (normals.size() != mesh.vertex_count())
    throw Error(ErrorCode::internal, "write_mesh: one normal per vertex expected");
  if (!options.vertex_colours.empty() && options.vertex_colours.size() != mesh.vertex_count())
    throw Error(ErrorCode::internal, "write_mesh: one colour per vertex expected");
  check_mesh_fits_format(path, mesh);
  AtomicOutputFile out(path);
  {
    FilePtr f(std::fopen(out.temp_path().c_str(), options.ascii || suffix == "obj" ? "w" : "wb"));
    if (!f) throw file_error(ErrorCode::io, path, "cannot be opened for writing");
    std::setvbuf(f.get(), nullptr, _IOFBF, 1 << 20);
    if (suffix == "ply")
      write_ply(f.get(), mesh, normals, accessibility, options);
    else
      write_obj(f.get(), mesh, normals, accessibility, options);
    if (std::ferror(f.get()) || std::fflush(f.get()) != 0)
      throw file_error(ErrorCode::io, path, "write failed (disk full?)");
    if (std::fclose(f.release()) != 0) throw file_error(ErrorCode::io, path, "write failed (disk full?)");
  }
  out.commit();
}

}  // namespace

void write_baked_mesh(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
                      const std::vector<float>& accessibility, const MeshWriteOptions& options) {
  if (accessibility.size() != mesh.vertex_count())
    throw Error(ErrorCode::internal, "write_baked_mesh: one value per vertex expected");
  write_any(path, mesh, normals, accessibility, options);
}

void write_mesh(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
                const MeshWriteOptions& options) {
  write_any(path, mesh, normals, {}, options);
}

}  // namespace aobox
