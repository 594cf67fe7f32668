// Adapter: stb_image_write (Sean Barrett, public domain; Debian's libstb-dev)
// behind write_png. The only file that includes it.
#include "output/image_png.h"

// stb's own code is not held to aobox's warning flags.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC  // keep stb's symbols private to this file
#include <stb_image_write.h>
#pragma GCC diagnostic pop

#include "core/error.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"

namespace aobox {

void write_png(const std::string& path, const RgbImage& image) {
  if (file_suffix(path) != "png") throw file_error(ErrorCode::usage, path, "image output must end in .png");
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
    throw Error(ErrorCode::internal, "write_png: empty or inconsistent image");
  AtomicOutputFile out(path);
  if (!stbi_write_png(out.temp_path().c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw file_error(ErrorCode::io, path, "write failed (disk full?)");
  out.commit();
}

}  // namespace aobox
