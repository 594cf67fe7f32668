// Adapter: OpenEXR 3.1 (Imf) and Imath's half behind write_lightmap_exr and
// read_lightmap_exr. The only file that includes OpenEXR.
#include "output/lightmap_exr.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <cstddef>
#include <fstream>
#include <memory>

#include "core/error.h"
#include "output/atomic_file.h"

namespace aobox {

void write_lightmap_exr(const std::string& path, const Lightmap& map, const ExrWriteOptions& options) {
  const size_t n = size_t(map.width) * size_t(map.height);
  if (map.width <= 0 || map.height <= 0 || map.value.size() != n || map.state.size() != n)
    throw Error(ErrorCode::internal, "write_lightmap_exr: empty or inconsistent lightmap");
  AtomicOutputFile out(path);
  try {
    Imf::Header header(map.width, map.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    header.lineOrder() = Imf::INCREASING_Y;
    for (const auto& [name, value] : options.attributes) header.insert(name, Imf::StringAttribute(value));
    Imf::PixelType type = options.half ? Imf::HALF : Imf::FLOAT;
    header.channels().insert("Y", Imf::Channel(type));
    if (options.coverage) {
      header.channels().insert("A", Imf::Channel(Imf::HALF));
      header.channels().insert("inside", Imf::Channel(Imf::HALF));
    }

    std::vector<half> y_half, coverage, inside;
    Imf::FrameBuffer fb;
    if (options.half) {
      y_half.resize(n);
      for (size_t i = 0; i < n; ++i) y_half[i] = half(map.value[i]);
      fb.insert("Y", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(y_half.data()), sizeof(half),
                                sizeof(half) * size_t(map.width)));
    } else {
      fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(map.value.data())),
                                sizeof(float), sizeof(float) * size_t(map.width)));
    }
    if (options.coverage) {
      coverage.resize(n);
      for (size_t i = 0; i < n; ++i) coverage[i] = half(map.covered(i) ? 1.0f : 0.0f);
      fb.insert("A", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(coverage.data()), sizeof(half),
                                sizeof(half) * size_t(map.width)));
      inside.resize(n);
      for (size_t i = 0; i < n; ++i) inside[i] = half(map.state[i] == TexelState::filled ? 1.0f : 0.0f);
      fb.insert("inside", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(inside.data()), sizeof(half),
                                     sizeof(half) * size_t(map.width)));
    }
    {
      // An OutputFile is complete only when destroyed: close it before the rename.
      Imf::OutputFile file(out.temp_path().c_str(), header);
      file.setFrameBuffer(fb);
      file.writePixels(map.height);
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw file_error(ErrorCode::io, path, std::string("OpenEXR write failed: ") + e.what());
  }
  out.commit();
}

ExrLightmap read_lightmap_exr(const std::string& path) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw file_error(ErrorCode::io, path, "cannot be opened");
  }
  ExrLightmap r;
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    Imath::Box2i dw = header.dataWindow();
    int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    const Imf::ChannelList& channels = header.channels();
    // aobox writes Y; other bakers (Blender) write R, G, B and A.
    std::vector<std::string> value_channels;
    if (channels.findChannel("Y")) {
      value_channels = {"Y"};
    } else {
      for (const char* c : {"R", "G", "B"})
        if (channels.findChannel(c)) value_channels.push_back(c);
    }
    if (value_channels.empty())
      throw file_error(ErrorCode::invalid_input, path,
                       "has neither a Y channel (aobox) nor R, G or B channels (other bakers)");
    r.half = channels.findChannel(value_channels[0])->type == Imf::HALF;
    r.has_coverage = channels.findChannel("A") != nullptr;
    r.has_inside_marks = channels.findChannel("inside") != nullptr;
    for (auto it = header.begin(); it != header.end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        r.attributes.emplace_back(it.name(), s->value());
    const size_t n = size_t(w) * size_t(h);
    r.map = Lightmap(w, h);
    std::vector<std::vector<float>> values(value_channels.size(), std::vector<float>(n, 0.0f));
    std::vector<float> a(n, 1.0f), inside(n, 0.0f);
    Imf::FrameBuffer fb;
    // OpenEXR addresses pixel (x, y) at base + x * xStride + y * yStride.
    const ptrdiff_t origin = (ptrdiff_t(dw.min.x) + ptrdiff_t(dw.min.y) * w) * ptrdiff_t(sizeof(float));
    auto slice = [&](std::vector<float>& v) {
      return Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v.data()) - origin, sizeof(float),
                        sizeof(float) * size_t(w));
    };
    for (size_t k = 0; k < value_channels.size(); ++k) fb.insert(value_channels[k], slice(values[k]));
    if (r.has_coverage) fb.insert("A", slice(a));
    if (r.has_inside_marks) fb.insert("inside", slice(inside));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    if (value_channels[0] == "Y") {
      r.map.value = std::move(values[0]);
      r.value_source = "Y";
    } else if (value_channels.size() == 3) {
      value_from_channels(values[0], values[1], values[2], r.map.value, r.value_source);
    } else {
      r.map.value = std::move(values[0]);
      r.value_source = value_channels[0];
    }
    // A > 0.5: aobox stores exactly 0 or 1, Blender 1 on baked pixels and the
    // image's own alpha (0 here) elsewhere.
    for (size_t i = 0; i < n; ++i)
      r.map.state[i] = !(a[i] > 0.5f) ? TexelState::empty : inside[i] > 0.5f ? TexelState::filled : TexelState::baked;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw file_error(ErrorCode::invalid_input, path, std::string("not a readable OpenEXR file: ") + e.what());
  }
  return r;
}

}  // namespace aobox
