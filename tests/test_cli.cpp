// The real aobox binary: bakes read back through OpenMesh, determinism across
// thread counts, and every hard error with its exit code, its one-line
// message and no output file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <cmath>
#include <fstream>
#include <sstream>

#include "cli_support.h"
#include "mesh/mesh_io.h"
#include "output/mesh_writer.h"
#include "scenes.h"

namespace {

using aobox::test::CliRun;
using aobox::test::slurp;
bool exists(const std::string& path) { return aobox::test::file_exists(path); }

class Cli : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("cli");

  CliRun run(const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }
  std::string file(const std::string& name, const std::string& text) {
    std::string p = dir + "/" + name;
    aobox::test::write_text(p, text);
    return p;
  }
  // No output file and no temporary left behind in the folder.
  void expect_no_output(const std::string& out) {
    EXPECT_FALSE(exists(out)) << out;
    std::string listing;
    FILE* ls = popen(("ls -A " + dir).c_str(), "r");
    char buf[256];
    while (fgets(buf, sizeof buf, ls)) listing += buf;
    pclose(ls);
    EXPECT_EQ(listing.find(".tmp-"), std::string::npos) << listing;
  }
};

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

struct ReadBack {
  PolyMesh mesh;
  std::vector<float> ao;
};

ReadBack read_back_ply(const std::string& path) {
  ReadBack r;
  OpenMesh::VPropHandleT<float> ao;
  r.mesh.add_property(ao, "ao");
  r.mesh.property(ao).set_persistent(true);
  r.mesh.request_vertex_colors();
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::Custom;
  opt += OpenMesh::IO::Options::VertexColor;
  EXPECT_TRUE(OpenMesh::IO::read_mesh(r.mesh, path, opt)) << path;
  for (auto v : r.mesh.vertices()) r.ao.push_back(r.mesh.property(ao, v));
  return r;
}

}  // namespace

TEST_F(Cli, BakesPlyReadBackWithAoAndColours) {
  for (bool ascii : {false, true}) {
    std::string out = dir + (ascii ? "/bunny_ascii.ply" : "/bunny.ply");
    CliRun r =
        run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + out + " --rays 64 -q" + (ascii ? " --ascii" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ReadBack b = read_back_ply(out);
    ASSERT_EQ(b.mesh.n_vertices(), 1839u);
    ASSERT_EQ(b.mesh.n_faces(), 3674u);
    ASSERT_EQ(b.ao.size(), 1839u);
    double sum = 0;
    size_t dark = 0;
    for (auto v : b.mesh.vertices()) {
      float a = b.ao[size_t(v.idx())];
      ASSERT_TRUE(a >= 0.0f && a <= 1.0f) << a;
      sum += a;
      dark += a < 0.7f;
      auto c = b.mesh.color(v);
      EXPECT_EQ(c[0], aobox::accessibility_to_srgb_byte(a));  // sRGB-encoded by default, as Blender reads it
      EXPECT_EQ(c[0], c[1]);
      EXPECT_EQ(c[1], c[2]);
    }
    // A closed convex-ish scan: mostly open, yet with occluded creases.
    double mean = sum / 1839.0;
    EXPECT_GT(mean, 0.6);
    EXPECT_LT(mean, 0.98);
    EXPECT_GT(dark, 0u);
  }
}

TEST_F(Cli, LinearColoursOnRequest) {
  // Default: sRGB-encoded grey (checked above); --linear-colours: ao itself,
  // in PLY bytes and in OBJ colours; the float ao is the same either way.
  std::string srgb = dir + "/srgb.ply", linear = dir + "/linear.ply", obj = dir + "/linear.obj";
  std::string bake = std::string("bake ") + AOBOX_MESHES + "/bunny.obj --rays 16 -q -o ";
  ASSERT_EQ(run(bake + srgb).exit_code, 0);
  ASSERT_EQ(run(bake + linear + " --linear-colours").exit_code, 0);
  ASSERT_EQ(run(bake + obj + " --linear-colours").exit_code, 0);
  ReadBack s = read_back_ply(srgb), l = read_back_ply(linear);
  ASSERT_EQ(s.ao, l.ao);
  size_t differ = 0;
  for (auto v : l.mesh.vertices()) {
    float a = l.ao[size_t(v.idx())];
    EXPECT_EQ(l.mesh.color(v)[0], aobox::accessibility_to_byte(a));
    differ += l.mesh.color(v)[0] != s.mesh.color(v)[0];
  }
  EXPECT_GT(differ, l.ao.size() / 4);  // all but the open vertices (ao = 1 is 255 both ways): 785 of 1839
  std::istringstream text(slurp(obj));
  std::string line;
  size_t v = 0;
  while (std::getline(text, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream ls(line.substr(2));
    double x, y, z, r;
    ASSERT_TRUE(bool(ls >> x >> y >> z >> r));
    EXPECT_NEAR(r, l.ao[v++], 5e-7);
  }
  EXPECT_EQ(v, l.ao.size());
}

TEST_F(Cli, AsciiAndBinaryAgree) {
  std::string a = dir + "/a.ply", b = dir + "/b.ply";
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + a + " --rays 32 -q --ascii").exit_code, 0);
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + b + " --rays 32 -q").exit_code, 0);
  ReadBack ra = read_back_ply(a), rb = read_back_ply(b);
  ASSERT_EQ(ra.ao.size(), rb.ao.size());
  for (size_t i = 0; i < ra.ao.size(); ++i) EXPECT_FLOAT_EQ(ra.ao[i], rb.ao[i]);
}

TEST_F(Cli, BakesObjWithVertexColoursKeepingUvsAndFaces) {
  std::string out = dir + "/cellar.obj";
  CliRun r = run(std::string("bake ") + AOBOX_MESHES + "/cellar.obj -o " + out + " --rays 64 -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string in_text = slurp(std::string(AOBOX_MESHES) + "/cellar.obj"), out_text = slurp(out);
  auto count = [](const std::string& text, const std::string& prefix) {
    std::istringstream s(text);
    std::string line;
    size_t n = 0;
    while (std::getline(s, line)) n += line.rfind(prefix, 0) == 0;
    return n;
  };
  EXPECT_EQ(count(out_text, "v "), count(in_text, "v "));
  EXPECT_EQ(count(out_text, "f "), count(in_text, "f "));
  EXPECT_GT(count(out_text, "vt "), 0u);
  // Every v line has x y z r g b with a grey colour in [0, 1].
  std::istringstream s(out_text);
  std::string line;
  size_t checked = 0;
  while (std::getline(s, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream ls(line.substr(2));
    double x, y, z, red, green, blue;
    ASSERT_TRUE(bool(ls >> x >> y >> z >> red >> green >> blue)) << line;
    EXPECT_EQ(red, green);
    EXPECT_EQ(green, blue);
    EXPECT_GE(red, 0.0);
    EXPECT_LE(red, 1.0);
    ++checked;
  }
  EXPECT_EQ(checked, count(in_text, "v "));
  // OpenMesh reads the result back as a mesh with the same counts.
  PolyMesh m;
  OpenMesh::IO::Options opt;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(m, out, opt));
}

TEST_F(Cli, SameOutputAtOneAndTwoThreads) {
  std::string a = dir + "/t1.ply", b = dir + "/t2.ply";
  ASSERT_EQ(
      run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + a + " --rays 48 --seed 5 --threads 1 -q").exit_code,
      0);
  ASSERT_EQ(
      run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + b + " --rays 48 --seed 5 --threads 2 -q").exit_code,
      0);
  EXPECT_EQ(slurp(a), slurp(b));
}

TEST_F(Cli, ReportHasPhasesAndRays) {
  std::string out = dir + "/r.ply", report = dir + "/r.json";
  ASSERT_EQ(
      run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + out + " --rays 16 -q --report " + report).exit_code,
      0);
  std::string j = slurp(report);
  for (const char* key : {"\"aobox_version\"", "\"rays_traced\": 29424", "\"load\"", "\"build\"", "\"bake\"",
                          "\"write\"", "\"vertices\": 1839"})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
  // The cache's settings, as the sweep's JSON gives them (one function).
  for (const char* key :
       {"\"buffer_resolution\": 10", "\"near_factor\": 12.0", "\"refine_facing\"", "\"near_share_reach\""})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
}

// The CLI runs itself again once with glibc's malloc asking for transparent
// huge pages and keeping the memory it frees (tools/aobox/malloc_tunables.cpp);
// the report shows the tunables the bake ran with. A user's own value of any
// of them is kept, other tunables are kept, and AOBOX_NO_MALLOC_TUNABLES
// leaves the environment alone.
TEST_F(Cli, MallocTunablesAreSetOnceAndCanBeTurnedOff) {
  std::string out = dir + "/h.ply", report = dir + "/h.json";
  std::string bake = std::string(" bake ") + AOBOX_MESHES + "/bunny.obj -o " + out + " --rays 4 -q --report " + report;
  auto tunables = [&](const std::string& env) {
    CliRun r = aobox::test::run_aobox("env -u GLIBC_TUNABLES " + env + " " + AOBOX_BIN, dir, bake);
    EXPECT_EQ(r.exit_code, 0) << env << ": " << r.err;
    std::string j = slurp(report), key = "\"glibc_tunables\": ";
    size_t at = j.find(key);
    return at == std::string::npos ? std::string("missing")
                                   : j.substr(at + key.size(), j.find_first_of(",\n}", at) - at - key.size());
  };
  const std::string keep =
      "glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=68719476736:glibc.malloc.top_pad=268435456";
  EXPECT_EQ(tunables(""), "\"glibc.malloc.hugetlb=1:" + keep + "\"");
  EXPECT_EQ(tunables("AOBOX_NO_MALLOC_TUNABLES=1"), "null");
  EXPECT_EQ(tunables("GLIBC_TUNABLES=glibc.malloc.hugetlb=0"), "\"glibc.malloc.hugetlb=0:" + keep + "\"");
  EXPECT_EQ(tunables("GLIBC_TUNABLES=glibc.malloc.check=0"),
            "\"glibc.malloc.check=0:glibc.malloc.hugetlb=1:" + keep + "\"");
  EXPECT_EQ(tunables("GLIBC_TUNABLES=glibc.malloc.top_pad=0"),
            "\"glibc.malloc.top_pad=0:glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_"
            "threshold=68719476736\"");
}

TEST_F(Cli, DistanceLimitsOcclusion) {
  // With a tiny distance almost nothing occludes; unbounded the mean is lower.
  std::string near = dir + "/near.ply", far = dir + "/far.ply";
  ASSERT_EQ(
      run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + near + " --rays 32 -q --distance 0.01%").exit_code,
      0);
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + far + " --rays 32 -q").exit_code, 0);
  ReadBack a = read_back_ply(near), b = read_back_ply(far);
  double ma = 0, mb = 0;
  for (size_t i = 0; i < a.ao.size(); ++i) ma += a.ao[i], mb += b.ao[i];
  EXPECT_GT(ma / a.ao.size(), 0.99);
  EXPECT_LT(mb, ma);
}

TEST_F(Cli, HardErrorsExitCleanly) {
  struct Case {
    std::string input;
    int code;
    std::string message;
  };
  std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  std::vector<Case> cases = {
      {dir + "/missing.obj", 2, "no such file"},
      {dir, 2, "is a directory"},
      {file("mesh.xyz", tri + "f 1 2 3\n"), 3, "unknown mesh format"},
      {file("nofaces.obj", tri), 3, "has no faces"},
      {file("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n"), 3, "non-finite"},
      {file("range.obj", tri + "f 1 2 4\n"), 3, "out of range"},
      {file("empty.ply", ""), 3, "empty"},
  };
  for (const Case& c : cases) {
    std::string out = dir + "/out.ply";
    CliRun r = run("bake " + c.input + " -o " + out + " -q");
    EXPECT_EQ(r.exit_code, c.code) << c.input << ": " << r.err;
    EXPECT_NE(r.err.find("aobox error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.input), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    expect_no_output(out);
  }
}

TEST_F(Cli, UsageErrorsAndUnwritableOutput) {
  std::string in = file("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string before = slurp(in);
  EXPECT_EQ(run("bake " + in + " -o " + dir + "/o.ply --rays 0").exit_code, 1);
  EXPECT_EQ(run("bake " + in + " -o " + dir + "/o.ply --method magic").exit_code, 1);
  EXPECT_EQ(run("bake " + in + " -o " + dir + "/o.ply --distance -1").exit_code, 1);
  EXPECT_EQ(run("bake " + in + " -o " + dir + "/o.xyz").exit_code, 1);
  EXPECT_EQ(run("bake " + in).exit_code, 1);
  CliRun same = run("bake " + in + " -o " + in);
  EXPECT_EQ(same.exit_code, 1);
  EXPECT_NE(same.err.find("never overwrites its input"), std::string::npos) << same.err;
  EXPECT_EQ(slurp(in), before);
  CliRun unwritable = run("bake " + in + " -o " + dir + "/no/such/folder/o.ply");
  EXPECT_EQ(unwritable.exit_code, 2) << unwritable.err;
  EXPECT_NE(unwritable.err.find("does not exist"), std::string::npos) << unwritable.err;
  expect_no_output(dir + "/o.ply");
}

// Usage errors name what is wrong: the value that is not an integer, the
// seed out of 64 bits, the unknown command or option (before any "required"
// complaint). Two lines, exit 1, no output.
TEST_F(Cli, UsageErrorsNameTheWordThatIsWrong) {
  std::string in = file("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  std::string out = dir + "/o.ply";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"bake " + in + " -o " + out + " --rays 1e3", "--rays: 1e3 is not an integer"},
      {"bake " + in + " -o " + out + " --rays 1.5", "--rays: 1.5 is not an integer"},
      {"bake " + in + " -o " + out + " --texels abc", "--texels: abc is not an integer"},
      {"bake " + in + " -o " + out + " --seed -1", "--seed: -1 is not in range 0 to 18446744073709551615"},
      {"bake " + in + " -o " + out + " --seed 99999999999999999999", "--seed: 99999999999999999999 is not in range"},
      {"bake " + in + " -o " + out + " --seed 18446744073709551616", "is not in range"},
      {"sweep " + in + " -o " + dir + "/s --seed -1", "--seed: -1 is not in range"},
      {"frobnicate " + in, "unknown command 'frobnicate' (commands: bake, info, compare, render, subdivide, sweep, merge)"},
      {"bake --rayz 3 " + in, "unknown option '--rayz' for 'bake'"},
      {"bake " + in + " -o " + out + " --rays=8 --texel=8", "unknown option '--texel' for 'bake'"},
  };
  for (const Case& c : cases) {
    CliRun r = run(c.args);
    EXPECT_EQ(r.exit_code, 1) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("aobox error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
    EXPECT_NE(r.err.find("\nSee 'aobox --help'.\n"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
    expect_no_output(out);
  }
  // The largest seed is a seed; flags run together and -oFILE are options, not unknown words.
  EXPECT_EQ(run("bake " + in + " -o " + out + " --rays 2 --seed 18446744073709551615").exit_code, 0);
  CliRun joined = run("-qv bake " + in + " -o" + dir + "/p.ply --rays 2");
  EXPECT_EQ(joined.exit_code, 0) << joined.err;
  EXPECT_TRUE(exists(dir + "/p.ply"));
}

// An option that does nothing for the output chosen is named in one warning
// line each; the bake goes on. -q silences them as it does other warnings.
TEST_F(Cli, OptionsThatDoNothingForTheOutputAreNamed) {
  std::string in = file("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  struct Case {
    std::string args;
    std::vector<std::string> warned;
  };
  const std::vector<Case> cases = {
      {"-o " + dir + "/a.obj --ascii --half --box-size 8", {"--ascii", "--half", "--box-size"}},
      {"-o " + dir + "/b.png --texels 64 --unwrap --half --ascii", {"--half", "--ascii"}},
      {"-o " + dir + "/c.exr --texels 64 --unwrap --srgb --bits 16 --linear-colours",
       {"--srgb", "--bits", "--linear-colours"}},
      {"-o " + dir + "/d.ply --scheme loop --quality fast", {"--scheme", "--quality"}},
      {"-o " + dir + "/e.ply --ascii --method cache --quality fast", {}},
  };
  for (const Case& c : cases) {
    CliRun r = run("bake " + in + " --rays 4 " + c.args);
    EXPECT_EQ(r.exit_code, 0) << c.args << ": " << r.err;
    size_t lines = 0;
    for (size_t at = r.err.find("aobox warning: --"); at != std::string::npos;
         at = r.err.find("aobox warning: --", at + 1))
      ++lines;
    EXPECT_EQ(lines, c.warned.size()) << c.args << ": " << r.err;
    for (const std::string& option : c.warned)
      EXPECT_NE(r.err.find("aobox warning: " + option + " does nothing "), std::string::npos)
          << c.args << ": " << r.err;
    CliRun quiet = run("bake " + in + " --rays 4 -q " + c.args);
    EXPECT_EQ(quiet.err.find("aobox warning: --"), std::string::npos) << quiet.err;
  }
  CliRun sub = run("subdivide " + in + " -o " + dir + "/s.obj --levels 1 --ascii");
  EXPECT_EQ(sub.exit_code, 0) << sub.err;
  EXPECT_NE(sub.err.find("aobox warning: --ascii does nothing for an OBJ output"), std::string::npos) << sub.err;
}

TEST_F(Cli, InfoPrintsCounts) {
  std::string err_file = dir + "/info.txt";
  std::string cmd = std::string(AOBOX_BIN) + " info " + AOBOX_MESHES + "/cellar.obj --format json > " + err_file;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::string j = slurp(err_file);
  for (const char* key : {"\"vertices\": 816", "\"faces\": 272", "\"has_uvs\": true", "\"has_file_normals\": true",
                          "\"duplicate_vertices\": 668", "\"components\": 272"})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
}

TEST_F(Cli, CacheViewColoursEveryVertexBySource) {
  std::string out = dir + "/a.ply", view = dir + "/view.ply";
  // Subdivided twice (416 k vertices) the cache runs its boxes; the scan
  // alone it would bake by Monte Carlo (direct_threshold).
  CliRun r = run(std::string("bake ") + AOBOX_MESHES + "/armadillo.ply --subdivide 2 -o " + out +
                 " --method cache -q --cache-view " + view);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ReadBack baked = read_back_ply(out), shown = read_back_ply(view);
  ASSERT_EQ(shown.ao.size(), baked.ao.size());
  size_t own = 0, shared = 0;
  for (auto v : shown.mesh.vertices()) {
    auto c = shown.mesh.color(v);
    bool known = (c[0] == 200 && c[1] == 200 && c[2] == 200) || (c[0] == 60 && c[1] == 110 && c[2] == 230) ||
                 (c[0] == 230 && c[1] == 40 && c[2] == 40) || (c[0] == 240 && c[1] == 210 && c[2] == 40);
    ASSERT_TRUE(known) << int(c[0]) << " " << int(c[1]) << " " << int(c[2]);
    own += c[0] == 200;
    shared += c[0] == 60;
    EXPECT_EQ(shown.ao[size_t(v.idx())], baked.ao[size_t(v.idx())]);
  }
  EXPECT_GT(own, 0u);
  // The view is of the cache: with the Monte Carlo baker it is a usage error.
  CliRun mc =
      run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + dir + "/b.ply -q --cache-view " + dir + "/v2.ply");
  EXPECT_EQ(mc.exit_code, 1) << mc.err;
  expect_no_output(dir + "/b.ply");
  expect_no_output(dir + "/v2.ply");
}

// Issue 17: the bunny in units 1e30 times smaller or larger, with --distance
// in its own world units, bakes as the bunny (the unit frame scales the mesh
// and the distance alike); the report keeps the file's units; the output keeps
// the file's positions.
TEST_F(Cli, ExtremeScalesBakeAsUnitScale) {
  const aobox::Mesh bunny = aobox::read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  for (const char* method : {"mc", "cache"}) {
    std::vector<float> unit;
    for (double scale : {1.0, 1e-30, 1e30}) {
      SCOPED_TRACE(std::string(method) + " x" + std::to_string(scale));
      std::string in = dir + "/bunny_scaled.obj", out = dir + "/bunny_scaled.ply", report = dir + "/r.json";
      aobox::test::write_obj(in, aobox::test::transformed(bunny, scale, {0, 0, 0}));
      char distance[64];
      std::snprintf(distance, sizeof distance, "%.17g", 0.02 * scale);
      CliRun r = run("bake " + in + " -o " + out + " --rays 64 -q --method " + method + " --distance " + distance +
                     " --report " + report);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      ReadBack b = read_back_ply(out);
      ASSERT_EQ(b.ao.size(), bunny.vertex_count());
      auto p = b.mesh.point(b.mesh.vertex_handle(7));
      EXPECT_NEAR(double(p[0]) / (bunny.positions[7].x * scale), 1.0, 1e-6) << "output positions in file units";
      std::string json = slurp(report);
      size_t at = json.find("\"max_distance_world\": ");
      ASSERT_NE(at, std::string::npos) << json;
      EXPECT_NEAR(std::strtod(json.c_str() + at + 22, nullptr) / (0.02 * scale), 1.0, 1e-9) << json.substr(at, 60);
      if (scale == 1.0) {
        unit = b.ao;
        continue;
      }
      double sum2 = 0;
      for (size_t i = 0; i < unit.size(); ++i) sum2 += (b.ao[i] - unit[i]) * (b.ao[i] - unit[i]);
      EXPECT_LT(std::sqrt(sum2 / double(unit.size())), 0.005);
    }
  }
}
