// The real binary: `aobox compare` on other bakers' files made here, byte by
// byte, without aobox's writers (an RGBA OpenEXR as Blender writes it, 16-bit
// PNGs in colour with alpha, sRGB or gamma 2.2, colour-only PLYs in ascii and
// big-endian binary), against the same values written by aobox: RMSE 0 where
// the values are the same numbers, and the channel and decoding reported.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "cli_support.h"
#include "mesh/mesh_check.h"
#include "output/lightmap.h"
#include "output/mesh_writer.h"
#include "scenes.h"

namespace {

using aobox::test::CliRun;

constexpr int kWidth = 37, kHeight = 23;  // not a power of two, not square: rows and columns cannot swap unseen

// Values in [0, 1] and a coverage pattern with holes, as a lightmap has.
struct Values {
  std::vector<float> value;
  std::vector<uint8_t> covered;
};

Values make_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Values v;
  for (size_t i = 0; i < n; ++i) {
    v.value.push_back(u(rng));
    v.covered.push_back(i % 7 != 3);  // one texel in seven left uncovered
  }
  return v;
}

// The same values as aobox writes them (write_lightmap), covered texels baked.
aobox::Lightmap as_lightmap(const Values& v) {
  aobox::Lightmap map(kWidth, kHeight);
  for (size_t i = 0; i < v.value.size(); ++i) {
    map.value[i] = v.value[i];
    map.state[i] = v.covered[i] ? aobox::TexelState::baked : aobox::TexelState::empty;
  }
  return map;
}

// --- a PNG writer of our own: stored (uncompressed) deflate blocks ---------

uint32_t crc32(const std::vector<uint8_t>& bytes, size_t from) {
  uint32_t crc = 0xffffffffu;
  for (size_t i = from; i < bytes.size(); ++i) {
    crc ^= bytes[i];
    for (int k = 0; k < 8; ++k) crc = (crc & 1) ? 0xedb88320u ^ (crc >> 1) : crc >> 1;  // PNG's CRC-32
  }
  return crc ^ 0xffffffffu;
}

void put32(std::vector<uint8_t>& b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(uint8_t(v >> s));
}

void chunk(std::vector<uint8_t>& png, const std::string& type, const std::vector<uint8_t>& data) {
  put32(png, uint32_t(data.size()));
  size_t start = png.size();
  png.insert(png.end(), type.begin(), type.end());
  png.insert(png.end(), data.begin(), data.end());
  put32(png, crc32(png, start));
}

// A 16-bit PNG of colour type 2 (RGB) or 6 (RGBA); `samples` channels per pixel.
// `colour_chunk` is "sRGB", "gAMA" with `gamma` (x 100000), or "" for none.
void write_png16(const std::string& path, int channels, const std::vector<uint16_t>& samples,
                 const std::string& colour_chunk, uint32_t gamma = 100000) {
  std::vector<uint8_t> raw;
  for (int y = 0; y < kHeight; ++y) {
    raw.push_back(0);  // filter None
    for (int i = 0; i < kWidth * channels; ++i) {
      uint16_t s = samples[size_t(y) * size_t(kWidth * channels) + size_t(i)];
      raw.push_back(uint8_t(s >> 8)), raw.push_back(uint8_t(s & 0xff));  // big-endian samples
    }
  }
  std::vector<uint8_t> z = {0x78, 0x01};            // zlib header: deflate, 32 KiB window, no dictionary
  for (size_t p = 0; p < raw.size(); p += 65535) {  // stored blocks hold at most 65535 bytes
    size_t len = std::min<size_t>(65535, raw.size() - p);
    z.push_back(p + len == raw.size() ? 1 : 0);  // BFINAL on the last, BTYPE 00 = stored
    z.push_back(uint8_t(len & 0xff)), z.push_back(uint8_t(len >> 8));
    z.push_back(uint8_t(~len & 0xff)), z.push_back(uint8_t((~len >> 8) & 0xff));
    z.insert(z.end(), raw.begin() + long(p), raw.begin() + long(p + len));
  }
  uint32_t a = 1, b = 0;  // Adler-32 of the uncompressed data
  for (uint8_t c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  put32(z, b << 16 | a);

  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> ihdr;
  put32(ihdr, kWidth), put32(ihdr, kHeight);
  ihdr.push_back(16);
  ihdr.push_back(channels == 4 ? 6 : 2);
  ihdr.push_back(0), ihdr.push_back(0), ihdr.push_back(0);
  chunk(png, "IHDR", ihdr);
  if (colour_chunk == "sRGB") chunk(png, "sRGB", {0});
  if (colour_chunk == "gAMA") {
    std::vector<uint8_t> g;
    put32(g, gamma);
    chunk(png, "gAMA", g);
  }
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), long(png.size()));
}

double srgb_encode(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }

class CompareForeign : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("compare-foreign");
  CliRun run(const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }
  nlohmann::json run_json(const std::string& args) {
    CliRun r = run(args + " --format json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    try {
      return nlohmann::json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.out;
      return {};
    }
  }
};

// --- OpenEXR ---------------------------------------------------------------

// R, G, B and A as float channels; `rgb` per texel, A from `covered`.
void write_rgba_exr(const std::string& path, const std::vector<std::array<float, 3>>& rgb,
                    const std::vector<uint8_t>* covered) {
  const size_t n = rgb.size();
  std::vector<float> c[4];
  for (auto& v : c) v.resize(n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) c[k][i] = rgb[i][size_t(k)];
    c[3][i] = covered ? float((*covered)[i]) : 1.0f;
  }
  Imf::Header header(kWidth, kHeight);
  const char* names[4] = {"R", "G", "B", "A"};
  Imf::FrameBuffer fb;
  for (int k = 0; k < (covered ? 4 : 3); ++k) {
    header.channels().insert(names[k], Imf::Channel(Imf::FLOAT));
    fb.insert(names[k],
              Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(c[k].data()), sizeof(float), sizeof(float) * kWidth));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(kHeight);
}

TEST_F(CompareForeign, RgbaExrAsBlenderWritesItEqualsAoboxsExr) {
  Values v = make_values(size_t(kWidth) * kHeight, 1);
  aobox::LightmapWriteOptions options;
  options.coverage = true;
  std::string ours = dir + "/aobox.exr", theirs = dir + "/blender.exr";
  aobox::write_lightmap(ours, as_lightmap(v), options);
  // Blender's layout: R = G = B = the value; uncovered texels carry a value
  // of their own (0.25, not 0), which only the alpha keeps out.
  std::vector<std::array<float, 3>> rgb;
  size_t covered = 0;
  for (size_t i = 0; i < v.value.size(); ++i) {
    float x = v.covered[i] ? v.value[i] : 0.25f;
    rgb.push_back({x, x, x});
    covered += v.covered[i];
  }
  write_rgba_exr(theirs, rgb, &v.covered);
  for (const auto& [a, b] : {std::pair{ours, theirs}, std::pair{theirs, ours}}) {
    nlohmann::json j = run_json("compare " + a + " " + b);
    EXPECT_EQ(j["rmse"], 0.0);
    EXPECT_EQ(j["max_abs"], 0.0);
    EXPECT_EQ(j["count"], covered);
  }
  nlohmann::json j = run_json("compare " + ours + " " + theirs);
  EXPECT_EQ(j["reference_value"], "Y");
  EXPECT_EQ(j["test_value"], "R");
  CliRun text = run("compare " + ours + " " + theirs);
  EXPECT_NE(text.out.find("value R"), std::string::npos) << text.out;

  // Without alpha every texel counts, so the uncovered texels of aobox's
  // file (0) against 0.25 are an error in one texel of seven.
  std::string no_alpha = dir + "/rgb.exr";
  write_rgba_exr(no_alpha, rgb, nullptr);
  j = run_json("compare " + ours + " " + no_alpha);
  EXPECT_EQ(j["count"], covered);  // aobox's coverage still applies
  EXPECT_EQ(j["rmse"], 0.0);
}

TEST_F(CompareForeign, ExrWithDifferingChannelsTakesTheLuminanceAndSaysSo) {
  Values v = make_values(size_t(kWidth) * kHeight, 2);
  std::string ours = dir + "/aobox.exr", theirs = dir + "/tinted.exr";
  aobox::LightmapWriteOptions options;
  options.coverage = true;
  aobox::write_lightmap(ours, as_lightmap(v), options);
  // G higher by 0.1 and B lower by 0.2 everywhere: the Rec. 709 luminance is
  // higher by 0.7152 * 0.1 - 0.0722 * 0.2 = 0.05708 (R alone would be 0).
  std::vector<std::array<float, 3>> rgb;
  for (float x : v.value) rgb.push_back({x, x + 0.1f, x - 0.2f});
  write_rgba_exr(theirs, rgb, &v.covered);
  nlohmann::json j = run_json("compare " + ours + " " + theirs);
  EXPECT_EQ(j["test_value"], "luminance");
  EXPECT_NEAR(j["mean_signed"].get<double>(), 0.7152 * 0.1 - 0.0722 * 0.2, 1e-6);
  EXPECT_NEAR(j["rmse"].get<double>(), 0.7152 * 0.1 - 0.0722 * 0.2, 1e-6);
}

// --- PNG ---------------------------------------------------------------------

TEST_F(CompareForeign, Png16BitColourWithAlphaEqualsAoboxsPng) {
  Values v = make_values(size_t(kWidth) * kHeight, 3);
  // Values on the 16-bit grid, so both files hold exactly the same numbers.
  for (float& x : v.value) x = float(std::lround(x * 65535.0) / 65535.0);
  std::string ours = dir + "/aobox16.png", theirs = dir + "/rgba16.png";
  aobox::LightmapWriteOptions options;
  options.coverage = true;
  options.png_bits = 16;
  aobox::write_lightmap(ours, as_lightmap(v), options);
  std::vector<uint16_t> samples;
  size_t covered = 0;
  for (size_t i = 0; i < v.value.size(); ++i) {
    uint16_t s = v.covered[i] ? uint16_t(std::lround(v.value[i] * 65535.0)) : 12345;
    samples.insert(samples.end(), {s, s, s, uint16_t(v.covered[i] ? 65535 : 0)});
    covered += v.covered[i];
  }
  write_png16(theirs, 4, samples, "gAMA", 100000);  // gamma 1.0: linear, as aobox's default
  nlohmann::json j = run_json("compare " + ours + " " + theirs);
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_EQ(j["count"], covered);
  EXPECT_EQ(j["test_value"], "R");
  EXPECT_EQ(j["test_encoding"], "linear");
  EXPECT_EQ(j["reference_value"], "grey");
}

TEST_F(CompareForeign, Png16BitSrgbAndGammaAreDecodedToLinear) {
  Values v = make_values(size_t(kWidth) * kHeight, 4);
  std::string ours = dir + "/aobox-linear.png", ours_srgb = dir + "/aobox-srgb.png";
  aobox::LightmapWriteOptions options;
  options.coverage = true;
  options.png_bits = 16;
  aobox::write_lightmap(ours, as_lightmap(v), options);
  options.srgb = true;
  aobox::write_lightmap(ours_srgb, as_lightmap(v), options);

  // sRGB-encoded the way aobox --srgb encodes: the same samples, so RMSE 0.
  std::vector<uint16_t> srgb, gamma22;
  for (float x : v.value) {
    uint16_t s = uint16_t(std::lround(srgb_encode(x) * 65535.0));
    srgb.insert(srgb.end(), {s, s, s});
    uint16_t g = uint16_t(std::lround(std::pow(double(x), 0.45455) * 65535.0));  // gAMA 45455 = 1/2.2
    gamma22.insert(gamma22.end(), {g, g, g});
  }
  write_png16(dir + "/srgb.png", 3, srgb, "sRGB");
  write_png16(dir + "/gamma.png", 3, gamma22, "gAMA", 45455);
  write_png16(dir + "/untagged.png", 3, srgb, "");
  nlohmann::json j = run_json("compare " + ours_srgb + " " + dir + "/srgb.png");
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_EQ(j["test_encoding"], "sRGB");
  // Against the linear file: only the 16-bit rounding differs (1/65535 of a
  // step of the curve; below 1e-4 where the curve is steepest near 0).
  j = run_json("compare " + ours + " " + dir + "/srgb.png");
  EXPECT_LT(j["max_abs"].get<double>(), 1e-4);
  j = run_json("compare " + ours + " " + dir + "/gamma.png");
  EXPECT_EQ(j["test_encoding"], "gamma 2.2");
  EXPECT_LT(j["max_abs"].get<double>(), 1e-3);  // x^(0.45455 * 2.19998): within 1e-4 of x, plus rounding near 0
  // A PNG that says nothing is taken as linear, and says so: sRGB samples read
  // as linear are much brighter.
  j = run_json("compare " + ours + " " + dir + "/untagged.png");
  EXPECT_EQ(j["test_encoding"], "linear (untagged)");
  EXPECT_GT(j["mean_signed"].get<double>(), 0.1);
}

// --- PLY with colours and no ao ----------------------------------------------

TEST_F(CompareForeign, ColourOnlyPlyAsciiFloatAndBinaryUcharWithAlphaEqualAoboxsBake) {
  aobox::Mesh mesh = aobox::test::sphere(1.0, 2);
  const size_t n = mesh.vertex_count();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> floats(n), bytes_as_values(n);
  std::vector<int> bytes(n);
  for (size_t i = 0; i < n; ++i) {
    floats[i] = u(rng);
    bytes[i] = byte(rng);
    bytes_as_values[i] = float(bytes[i] / 255.0);
  }
  std::string ours_f = dir + "/aobox-f.ply", ours_b = dir + "/aobox-b.ply";
  aobox::write_baked_mesh(ours_f, mesh, aobox::vertex_normals(mesh), floats);
  aobox::write_baked_mesh(ours_b, mesh, aobox::vertex_normals(mesh), bytes_as_values);

  // Ascii, float colours, positions and normals as Blender's would be.
  std::string ascii = dir + "/float-colours.ply";
  {
    std::FILE* f = std::fopen(ascii.c_str(), "w");
    std::fprintf(f, "ply\nformat ascii 1.0\nelement vertex %zu\n", n);
    std::fprintf(f, "property float x\nproperty float y\nproperty float z\n");
    std::fprintf(f, "property float nx\nproperty float ny\nproperty float nz\n");
    std::fprintf(f, "property float red\nproperty float green\nproperty float blue\n");
    std::fprintf(f, "element face %zu\nproperty list uchar int vertex_indices\nend_header\n", mesh.face_count());
    std::vector<aobox::Vec3f> normals = aobox::vertex_normals(mesh);
    for (size_t v = 0; v < n; ++v) {
      const auto& p = mesh.positions[v];
      std::fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", double(float(p.x)), double(float(p.y)),
                   double(float(p.z)), double(normals[v].x), double(normals[v].y), double(normals[v].z),
                   double(floats[v]), double(floats[v]), double(floats[v]));
    }
    for (size_t face = 0; face < mesh.face_count(); ++face) {
      std::fprintf(f, "%u", mesh.face_size(face));
      for (uint32_t k = 0; k < mesh.face_size(face); ++k)
        std::fprintf(f, " %u", mesh.face_vertices[mesh.face_offsets[face] + k]);
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }
  nlohmann::json j = run_json("compare " + ours_f + " " + ascii);
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_EQ(j["count"], n);
  EXPECT_EQ(j["test_value"], "R (float red)");
  EXPECT_EQ(j["reference_value"], "ao");
  j = run_json("compare " + ascii + " " + ours_f);  // as the reference side too
  EXPECT_EQ(j["rmse"], 0.0);

  // Binary big-endian, uchar colours with alpha 0 on every fifth vertex,
  // which must not count (their colour is off by far).
  std::string binary = dir + "/uchar-colours.ply";
  size_t counted = 0;
  {
    std::ofstream f(binary, std::ios::binary);
    f << "ply\nformat binary_big_endian 1.0\ncomment made by the test\nelement vertex " << n << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
      << "element face " << mesh.face_count() << "\nproperty list uchar int vertex_indices\nend_header\n";
    auto put_be = [&](const void* p, size_t bytes_n) {
      const char* c = static_cast<const char*>(p);
      for (size_t k = bytes_n; k-- > 0;) f.put(c[k]);
    };
    for (size_t v = 0; v < n; ++v) {
      for (double x : {mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z}) {
        float xf = float(x);
        put_be(&xf, 4);
      }
      bool hidden = v % 5 == 0;
      unsigned char c = hidden ? uint8_t(255 - bytes[v]) : uint8_t(bytes[v]);
      f.put(char(c)), f.put(char(c)), f.put(char(c)), f.put(char(hidden ? 0 : 255));
      counted += !hidden;
    }
    for (size_t face = 0; face < mesh.face_count(); ++face) {
      f.put(char(mesh.face_size(face)));
      for (uint32_t k = 0; k < mesh.face_size(face); ++k) {
        int32_t index = int32_t(mesh.face_vertices[mesh.face_offsets[face] + k]);
        put_be(&index, 4);
      }
    }
  }
  j = run_json("compare " + ours_b + " " + binary);
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_EQ(j["count"], counted);
  EXPECT_EQ(j["test_value"], "R (uchar red)");
  EXPECT_EQ(j["max_position_difference"], 0.0);
}

TEST_F(CompareForeign, SkipInsideLeavesOutTheTexelsAoboxMarked) {
  Values v = make_values(size_t(kWidth) * kHeight, 6);
  aobox::Lightmap map = as_lightmap(v);
  size_t marked = 0, covered = 0;
  for (size_t i = 0; i < map.value.size(); ++i) {
    if (map.covered(i) && i % 11 == 0) map.state[i] = aobox::TexelState::filled, ++marked;
    covered += map.covered(i);
  }
  aobox::LightmapWriteOptions options;
  options.coverage = true;
  std::string ours = dir + "/aobox.exr", theirs = dir + "/dark-inside.exr";
  aobox::write_lightmap(ours, map, options);
  // The other baker leaves the inside texels dark (0).
  std::vector<std::array<float, 3>> rgb;
  for (size_t i = 0; i < map.value.size(); ++i) {
    float x = map.state[i] == aobox::TexelState::filled ? 0.0f : map.value[i];
    rgb.push_back({x, x, x});
  }
  write_rgba_exr(theirs, rgb, &v.covered);
  nlohmann::json all = run_json("compare " + ours + " " + theirs);
  EXPECT_EQ(all["count"], covered);
  EXPECT_GT(all["rmse"].get<double>(), 0.05);
  nlohmann::json skipped = run_json("compare " + ours + " " + theirs + " --skip-inside");
  EXPECT_EQ(skipped["count"], covered - marked);
  EXPECT_EQ(skipped["inside_skipped"], marked);
  EXPECT_EQ(skipped["rmse"], 0.0);
  // Two files without aobox's marks: a usage error.
  EXPECT_EQ(run("compare " + theirs + " " + theirs + " --skip-inside").exit_code, 1);
}

}  // namespace
