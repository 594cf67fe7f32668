// The real binary: `aobox compare` on bakes with known differences (JSON and
// text, heatmap read back), `aobox render` PNGs read back with stb_image, and
// the errors of both with their exit codes and no output left behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mesh/mesh_check.h"
#include "metrics/baked_values.h"
#include "output/colour_ramp.h"
#include "output/mesh_writer.h"
#include "output/preview.h"
#include "cli_support.h"
#include "scenes.h"

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace {

using aobox::test::CliRun;
using aobox::test::slurp;
bool exists(const std::string& path) { return aobox::test::file_exists(path); }

struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return rgb.data() + 3 * (size_t(y) * size_t(width) + size_t(x)); }
  bool is_background(int x, int y) const {
    const unsigned char* p = at(x, y);
    return p[0] == aobox::kPreviewBackground[0] && p[1] == aobox::kPreviewBackground[1] &&
           p[2] == aobox::kPreviewBackground[2];
  }
};

Image load_png(const std::string& path) {
  Image image;
  int channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &image.width, &image.height, &channels, 3);
  EXPECT_NE(data, nullptr) << path << ": " << stbi_failure_reason();
  if (!data) return image;
  EXPECT_EQ(channels, 3) << "an RGB PNG";
  image.rgb.assign(data, data + size_t(image.width) * size_t(image.height) * 3);
  stbi_image_free(data);
  return image;
}

class CompareRender : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("compare");
  aobox::Mesh sphere = aobox::test::sphere(1.0, 3);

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
  // A bake of `mesh` with the given values, written as `aobox bake` writes it.
  std::string bake(const std::string& name, const std::vector<float>& ao, const aobox::Mesh* mesh = nullptr) {
    const aobox::Mesh& m = mesh ? *mesh : sphere;
    std::string path = dir + "/" + name;
    aobox::write_baked_mesh(path, m, aobox::vertex_normals(m), ao);
    return path;
  }
  std::string constant_bake(const std::string& name, float value) {
    return bake(name, std::vector<float>(sphere.vertex_count(), value));
  }
  // No temporary file left in the folder.
  void expect_no_temporaries() {
    std::string listing;
    FILE* ls = popen(("ls -A " + dir).c_str(), "r");
    char buf[256];
    while (fgets(buf, sizeof buf, ls)) listing += buf;
    pclose(ls);
    EXPECT_EQ(listing.find(".tmp-"), std::string::npos) << listing;
  }
};

// --- compare -------------------------------------------------------------------

TEST_F(CompareRender, RealBakeAgainstItselfIsAllZeros) {
  std::string a = dir + "/bunny.ply";
  CliRun r = run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + a + " --rays 16 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = run_json("compare " + a + " " + a);
  EXPECT_EQ(j["count"], 1839);
  EXPECT_EQ(j["vertices"], 1839);
  for (const char* key : {"rmse", "mae", "mean_signed", "p95_abs", "p99_abs", "max_abs"})
    EXPECT_EQ(j[key].get<double>(), 0.0) << key;
  EXPECT_EQ(j["over_threshold"], 0);
  EXPECT_EQ(j["threshold"].get<double>(), 0.05);
  EXPECT_TRUE(j["heatmap"].is_null());
}

TEST_F(CompareRender, ObjAndPlyBakesOfOneRunAgreeToSixDecimals) {
  std::string ply = dir + "/b.ply", obj = dir + "/b.obj";
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + ply + " --rays 16 -q").exit_code, 0);
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + obj + " --rays 16 -q").exit_code, 0);
  nlohmann::json j = run_json("compare " + ply + " " + obj);
  EXPECT_EQ(j["count"], 1839);
  EXPECT_LE(j["max_abs"].get<double>(), 6e-7);  // OBJ colours carry 6 decimals
}

TEST_F(CompareRender, ConstantOffsetGivesExactMetricsAndHeatmap) {
  // 0.5 and 0.625 are exact floats: every error is exactly +0.125.
  std::string a = constant_bake("a.ply", 0.5f), b = constant_bake("b.ply", 0.625f);
  std::string heat = dir + "/heat.ply";
  nlohmann::json j = run_json("compare " + a + " " + b + " --heatmap " + heat + " --heatmap-scale 0.25");
  size_t n = sphere.vertex_count();
  EXPECT_EQ(j["count"], n);
  for (const char* key : {"rmse", "mae", "mean_signed", "p95_abs", "p99_abs", "max_abs"})
    EXPECT_EQ(j[key].get<double>(), 0.125) << key;
  EXPECT_EQ(j["over_threshold"], n);
  EXPECT_EQ(j["over_threshold_fraction"].get<double>(), 1.0);
  EXPECT_EQ(j["heatmap"]["path"], heat);
  EXPECT_EQ(j["heatmap"]["scale"].get<double>(), 0.25);

  // Reversed, the mean turns negative and nothing else changes.
  nlohmann::json k = run_json("compare " + b + " " + a + " --threshold 0.2");
  EXPECT_EQ(k["mean_signed"].get<double>(), -0.125);
  EXPECT_EQ(k["rmse"].get<double>(), 0.125);
  EXPECT_EQ(k["over_threshold"], 0);

  // The heatmap: B's mesh, ao = B - A, colour = the ramp at 0.125 / 0.25 (pale yellow).
  aobox::BakedMesh h = aobox::read_baked_accessibility(heat);
  ASSERT_EQ(h.mesh.vertex_count(), n);
  EXPECT_EQ(h.mesh.face_count(), sphere.face_count());
  for (float e : h.accessibility) ASSERT_EQ(e, 0.125f);
  OpenMesh::PolyMesh_ArrayKernelT<> pm;
  pm.request_vertex_colors();
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexColor;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(pm, heat, opt));
  aobox::Rgb8 expected = aobox::error_ramp_colour(0.125, 0.25);
  EXPECT_EQ(expected, (aobox::Rgb8{0xff, 0xff, 0xbf}));
  for (auto v : pm.vertices()) {
    auto c = pm.color(v);
    ASSERT_EQ(c[0], expected[0]);
    ASSERT_EQ(c[1], expected[1]);
    ASSERT_EQ(c[2], expected[2]);
  }
  expect_no_temporaries();
}

TEST_F(CompareRender, OneOutlierInText) {
  std::vector<float> ref(sphere.vertex_count(), 0.25f), test = ref;
  test[17] = 0.75f;
  std::string a = bake("a.ply", ref), b = bake("b.ply", test);
  CliRun r = run("compare " + a + " " + b);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("max |error|:  0.500000 (vertex 17)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("p99 |error|:  0.000000"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("over 0.05:    1 "), std::string::npos) << r.out;
  nlohmann::json j = run_json("compare " + a + " " + b);
  EXPECT_EQ(j["max_abs_vertex"], 17);
  EXPECT_DOUBLE_EQ(j["mae"].get<double>(), 0.5 / double(sphere.vertex_count()));
}

TEST_F(CompareRender, MismatchedVertexCountsAreInvalidInput) {
  aobox::Mesh small = aobox::test::sphere(1.0, 1);
  std::string a = constant_bake("a.ply", 0.5f);
  std::string b = bake("small.ply", std::vector<float>(small.vertex_count(), 0.5f), &small);
  std::string heat = dir + "/heat.ply";
  CliRun r = run("compare " + a + " " + b + " --heatmap " + heat);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("aobox error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(a + " has " + std::to_string(sphere.vertex_count()) + " vertices"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(b + " has " + std::to_string(small.vertex_count())), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(exists(heat));
  expect_no_temporaries();
}

TEST_F(CompareRender, MissingAoIsInvalidInput) {
  std::string plain = dir + "/plain.ply";
  aobox::test::write_text(plain,
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  std::string a = constant_bake("a.ply", 0.5f);
  for (const std::string& args : {"compare " + a + " " + plain, "compare " + plain + " " + a}) {
    CliRun r = run(args);
    EXPECT_EQ(r.exit_code, 3) << args << ": " << r.err;
    EXPECT_NE(r.err.find(plain + ": has neither a per-vertex 'ao' property nor vertex colours"), std::string::npos) << r.err;
  }
  // An OBJ without colours (a mesh, not a bake).
  std::string obj = dir + "/plain.obj";
  aobox::test::write_obj(obj, sphere);
  CliRun r = run("compare " + a + " " + obj);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(obj), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no colour"), std::string::npos) << r.err;
}

TEST_F(CompareRender, CompareUsageAndIoErrors) {
  std::string a = constant_bake("a.ply", 0.5f);
  CliRun r = run("compare " + a + " " + a + " --heatmap " + dir + "/heat.obj");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("See 'aobox --help'."), std::string::npos) << r.err;
  r = run("compare " + a + " " + a + " --heatmap " + a);
  EXPECT_EQ(r.exit_code, 1) << r.err;  // never overwrites an input
  r = run("compare " + a + " " + dir + "/missing.ply");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run("compare " + a + " " + a + " --threshold -1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run("compare " + a + " " + a + " --heatmap " + dir + "/no/such/folder/heat.ply");
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// --- render --------------------------------------------------------------------

TEST_F(CompareRender, RenderOnesAndZerosDifferOnlyOnTheMesh) {
  std::string ones = constant_bake("ones.ply", 1.0f), zeros = constant_bake("zeros.ply", 0.0f);
  std::string png1 = dir + "/ones.png", png0 = dir + "/zeros.png";
  ASSERT_EQ(run("render " + ones + " -o " + png1 + " --width 160 --height 100 -q").exit_code, 0);
  CliRun r = run("render " + zeros + " -o " + png0 + " --width 160 --height 100 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Image i1 = load_png(png1), i0 = load_png(png0);
  ASSERT_EQ(i1.width, 160);
  ASSERT_EQ(i1.height, 100);
  ASSERT_EQ(i0.width, 160);
  ASSERT_EQ(i0.height, 100);

  size_t background = 0, mesh = 0;
  double cx = 0, cy = 0;
  for (int y = 0; y < i1.height; ++y)
    for (int x = 0; x < i1.width; ++x) {
      // Background: identical in both, and where one is background so is the other.
      ASSERT_EQ(i1.is_background(x, y), i0.is_background(x, y)) << x << "," << y;
      if (i1.is_background(x, y)) {
        ++background;
        continue;
      }
      const unsigned char *p1 = i1.at(x, y), *p0 = i0.at(x, y);
      // Mesh (or silhouette) pixels: the open bake brighter in every channel.
      for (int k = 0; k < 3; ++k) ASSERT_GT(p1[k], p0[k]) << x << "," << y;
      ++mesh;
      cx += x;
      cy += y;
      bool inside = p0[0] == 0 && p0[1] == 0 && p0[2] == 0;  // all four samples on the mesh
      if (inside) {
        EXPECT_EQ(p1[0], p1[1]);  // grey
        EXPECT_EQ(p1[1], p1[2]);
        EXPECT_GE(p1[0], 190);  // 255 * (1 - headlight weight 0.25), rounded down
      }
    }
  // The sphere is framed: a good part of the image, centred.
  EXPECT_GT(mesh, size_t(0.2 * 160 * 100));
  EXPECT_GT(background, size_t(0.2 * 160 * 100));
  EXPECT_NEAR(cx / double(mesh), 79.5, 2.0);
  EXPECT_NEAR(cy / double(mesh), 49.5, 2.0);
}

TEST_F(CompareRender, RenderIsTheSameAtAnyThreadCount) {
  std::string a = dir + "/bunny.ply";
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + a + " --rays 16 -q").exit_code, 0);
  ASSERT_EQ(run("render " + a + " -o " + dir + "/t1.png --width 120 --height 90 --threads 1").exit_code, 0);
  ASSERT_EQ(run("render " + a + " -o " + dir + "/t4.png --width 120 --height 90 --threads 4").exit_code, 0);
  EXPECT_EQ(slurp(dir + "/t1.png"), slurp(dir + "/t4.png"));
  Image img = load_png(dir + "/t1.png");
  EXPECT_EQ(img.width, 120);
  EXPECT_EQ(img.height, 90);
}

TEST_F(CompareRender, RenderHeatmapUsesTheRampAndScale) {
  std::string a = constant_bake("a.ply", 0.5f), b = constant_bake("b.ply", 0.625f);
  std::string heat = dir + "/heat.ply";
  ASSERT_EQ(run("compare " + a + " " + b + " --heatmap " + heat).exit_code, 0);
  // |error| 0.125 at scale 0.05: beyond full red. At scale 100: dark blue.
  ASSERT_EQ(run("render " + heat + " -o " + dir + "/red.png --heatmap --width 64 --height 64").exit_code, 0);
  ASSERT_EQ(run("render " + heat + " -o " + dir + "/blue.png --heatmap --scale 100 --width 64 --height 64").exit_code,
            0);
  Image red = load_png(dir + "/red.png"), blue = load_png(dir + "/blue.png");
  ASSERT_EQ(red.width, 64);
  size_t mesh = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      ASSERT_EQ(red.is_background(x, y), blue.is_background(x, y));
      if (red.is_background(x, y)) continue;
      ++mesh;
      const unsigned char *r = red.at(x, y), *b = blue.at(x, y);
      EXPECT_GT(r[0], r[2]) << "red wins in the red image";
      EXPECT_GT(b[2], b[0]) << "blue wins in the blue image";
    }
  EXPECT_GT(mesh, 500u);
}

TEST_F(CompareRender, CullBackfacesSeesThroughFacesTurnedAway) {
  // The default camera looks at the +z side of the z = 0 plane (front = +z).
  auto count_mesh_pixels = [&](const aobox::Mesh& mesh, const std::string& flags) {
    std::string baked = bake("plane.ply", std::vector<float>(mesh.vertex_count(), 1.0f), &mesh);
    std::string png = dir + "/plane.png";
    CliRun r = run("render " + baked + " -o " + png + " --width 48 --height 32 " + flags);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Image img = load_png(png);
    size_t n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) n += !img.is_background(x, y);
    return n;
  };
  aobox::Mesh up, down;
  aobox::test::add_grid(up, -1, 1, -1, 1, 0, 4, true);
  aobox::test::add_grid(down, -1, 1, -1, 1, 0, 4, false);
  size_t seen = count_mesh_pixels(up, "");
  EXPECT_GT(seen, 100u);
  EXPECT_EQ(count_mesh_pixels(up, "--cull-backfaces"), seen);
  EXPECT_EQ(count_mesh_pixels(down, ""), seen);  // both sides show by default
  EXPECT_EQ(count_mesh_pixels(down, "--cull-backfaces"), 0u);
}

TEST_F(CompareRender, RenderErrors) {
  std::string a = constant_bake("a.ply", 0.5f);
  CliRun r = run("render " + a + " -o " + dir + "/out.jpg");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run("render " + a + " -o " + dir + "/out.png --width 0");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run("render " + a + " -o " + dir + "/out.png --elevation 90");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  r = run("render " + dir + "/missing.ply -o " + dir + "/out.png");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  std::string obj = dir + "/plain.obj";
  aobox::test::write_obj(obj, sphere);
  r = run("render " + obj + " -o " + dir + "/out.png");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(obj), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.png"));
  EXPECT_FALSE(exists(dir + "/out.jpg"));
  expect_no_temporaries();
}

}  // namespace
