// Bad input through the real binary (issue 6): every case must end with the
// exit code README documents (1 usage, 2 I/O, 3 invalid input), one line
// "aobox error: FILE: problem" on stderr (usage errors add the line "See
// 'aobox --help'."), no output file and no temporary left behind, and the
// input file byte for byte as it was. Complements Cli.HardErrorsExitCleanly
// and Cli.UsageErrorsAndUnwritableOutput in test_cli.cpp, which cover a
// missing file, a directory, an unknown suffix, no faces, NaN and an index
// out of range in OBJ, an empty PLY, --rays 0, --method magic, --distance -1,
// a bad output suffix, a missing -o, the input as output and a missing
// output folder.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "scenes.h"

namespace {

using aobox::test::CliRun;
using aobox::test::slurp;

template <typename T>
std::string bytes(const T& value) {
  return std::string(reinterpret_cast<const char*>(&value), sizeof value);
}
std::string floats(std::initializer_list<float> values) {
  std::string s;
  for (float v : values) s += bytes(v);
  return s;
}
std::string ints(std::initializer_list<int32_t> values) {
  std::string s;
  for (int32_t v : values) s += bytes(v);
  return s;
}

const std::string kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
const std::string kPlyAsciiHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
// A binary PLY of one triangle; `vertices` replaces the 9 coordinates, `face` the face record.
std::string binary_ply(const std::string& vertices, const std::string& face, const std::string& vertex_count = "3",
                       const std::string& face_count = "1") {
  return "ply\nformat binary_little_endian 1.0\nelement vertex " + vertex_count +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + face_count +
         "\nproperty list uchar int vertex_indices\nend_header\n" + vertices + face;
}
const std::string kThreeVertices = floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
std::string face_record(std::initializer_list<int32_t> indices) {
  return std::string(1, char(indices.size())) + ints(indices);
}
// A binary STL of `triangles` records, claiming `claimed` in its header.
std::string binary_stl(uint32_t claimed, int triangles, float bad = 0.0f) {
  std::string s(80, '\0');
  s += bytes(claimed);
  for (int t = 0; t < triangles; ++t) s += floats({0, 0, 1, 0, 0, 0, 1, bad, 0, 0, 1, 0}) + std::string(2, '\0');
  return s;
}

class BadInput : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("bad-input");
  std::string in_dir = dir + "/in", out_dir = dir + "/out";

  void SetUp() override {
    ASSERT_EQ(::mkdir(in_dir.c_str(), 0755), 0);
    ASSERT_EQ(::mkdir(out_dir.c_str(), 0755), 0);
  }
  void TearDown() override {
    ::chmod(out_dir.c_str(), 0755);
    std::string cmd = "rm -rf " + dir;
    std::system(cmd.c_str());
  }

  CliRun run(const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }
  std::string input(const std::string& name, const std::string& content) {
    std::string path = in_dir + "/" + name;
    aobox::test::write_text(path, content);
    return path;
  }
  std::string listing(const std::string& folder) {
    std::string text;
    FILE* ls = popen(("ls -A " + folder).c_str(), "r");
    char buf[256];
    while (fgets(buf, sizeof buf, ls)) text += buf;
    pclose(ls);
    return text;
  }

  // Runs `args`, expects `code`, one error line naming `names` and containing
  // `problem`, nothing in the output folder, and `input` unchanged.
  void expect_clean_failure(const std::string& args, int code, const std::string& names, const std::string& problem,
                            const std::string& input_path = "") {
    SCOPED_TRACE(args);
    std::system(("rm -f " + out_dir + "/* " + out_dir + "/.[!.]*").c_str());  // what an earlier case left
    std::string before = input_path.empty() ? std::string() : slurp(input_path);
    CliRun r = run(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(r.err.rfind("aobox error: ", 0), 0u) << r.err;
    std::string first = r.err.substr(0, r.err.find('\n'));
    if (!names.empty()) EXPECT_NE(first.find(names), std::string::npos) << r.err;
    EXPECT_NE(first.find(problem), std::string::npos) << "expected '" << problem << "' in: " << r.err;
    size_t lines = size_t(std::count(r.err.begin(), r.err.end(), '\n'));
    if (code == 1) {
      EXPECT_EQ(lines, 2u) << r.err;
      EXPECT_NE(r.err.find("\nSee 'aobox --help'.\n"), std::string::npos) << r.err;
    } else {
      EXPECT_EQ(lines, 1u) << r.err;
    }
    EXPECT_EQ(listing(out_dir), "") << "output or temporary left behind";
    if (!input_path.empty()) EXPECT_EQ(slurp(input_path), before) << "input changed";
  }
  void expect_invalid(const std::string& name, const std::string& content, const std::string& problem) {
    std::string path = input(name, content);
    expect_clean_failure("bake " + path + " -o " + out_dir + "/out.ply -q", 3, path, problem, path);
  }
};

}  // namespace

TEST_F(BadInput, EmptyFiles) {
  for (const char* name : {"empty.obj", "empty.off", "empty.stl"}) expect_invalid(name, "", "file is empty");
}

TEST_F(BadInput, TruncatedFiles) {
  // A binary PLY written by aobox itself, cut in half.
  std::string whole = dir + "/whole.ply";
  ASSERT_EQ(run(std::string("bake ") + AOBOX_MESHES + "/bunny.obj -o " + whole + " --rays 1 -q").exit_code, 0);
  std::string ply = slurp(whole);
  ASSERT_GT(ply.size(), 10000u);
  expect_invalid("half.ply", ply.substr(0, ply.size() / 2), "PLY element 'vertex' ends at entry");
  // Cut in the header, in the vertices, in a face line.
  expect_invalid("header_cut.ply", ply.substr(0, ply.find("end_header") - 3), "truncated or corrupt");
  expect_invalid("upper_magic.ply", "PLY\nformat ascii\n\0\0es f", "format line is not 'format ascii 1.0'");
  expect_invalid("no_magic.ply", "element vertex 3\n", "does not start with 'ply'");
  // "elemen0t" is a header line without a keyword, read as a comment (issue 18).
  expect_invalid("space_magic.ply", " ply\nformat ascii 1.0\ncomment seed\nelemen0t", "no end_header");
  expect_invalid("no_end_header.ply", kPlyAsciiHeader.substr(0, kPlyAsciiHeader.size() - 11), "no end_header");
  expect_invalid("vertices_cut.ply", kPlyAsciiHeader + "0 0 0\n1 0",
                 "PLY element 'vertex' ends at entry 1 of 3 (truncated)");
  expect_invalid("cut.obj", kTriangleObj + "f 1 2 3\nf 1 2", "line 5: face has 2 vertices");
  expect_invalid("cut.off", "OFF\n3 1 0\n0 0 0\n1 0", "vertex has fewer than 3 coordinates");
  expect_invalid("cut_faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "ends after 1 of 2 faces (truncated)");
  expect_invalid("cut.stl", binary_stl(12, 6), "binary STL header claims 12 triangles");
  // OpenMesh's OFF reader grew without bound on these (found by fuzz/fuzz_load_bake).
  expect_invalid("no_counts.off", "COFFp", "does not start with an OFF header ('COFFp')");
  expect_invalid("two_counts.off", "OFF\n3 1\n", "OFF header has no vertex, face and edge counts");
  expect_invalid("glued_header.off", "OFF0 0*", "does not start with an OFF header ('OFF0')");
  expect_invalid("binary.off", "OFF BINARY\n" + std::string(12, '\x7f'), "binary OFF is not supported");
}

TEST_F(BadInput, RandomBytes) {
  std::mt19937 rng(2024);
  for (const char* suffix : {"obj", "ply", "off", "stl"})
    for (int k = 0; k < 3; ++k) {
      std::string content(size_t(64 + 997 * k), '\0');
      for (char& c : content) c = char(rng() & 0xff);
      if (k == 2 && std::string(suffix) == "ply") content = "ply\n" + content;  // past the magic word
      expect_invalid(std::string("random") + std::to_string(k) + "." + suffix, content, "");
    }
  // OBJ random bytes say so rather than "has no vertices".
  std::string content(3000, '\0');
  for (char& c : content) c = char(rng() & 0xff);
  expect_invalid("random.obj", content, "looks like binary data, not OBJ text");
}

// ASCII saved as UTF-16 without a byte-order mark: each format says what the
// file looks like (an STL said "binary STL header claims 2097162 triangles",
// an OBJ "has no vertices").
TEST_F(BadInput, Utf16WithoutByteOrderMarkIsNamed) {
  auto utf16_le = [](const std::string& ascii) {
    std::string out;
    for (char c : ascii) out += std::string{c, '\0'};
    return out;
  };
  auto utf16_be = [](const std::string& ascii) {
    std::string out;
    for (char c : ascii) out += std::string{'\0', c};
    return out;
  };
  const std::string stl =
      "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
      "  endloop\n endfacet\nendsolid x\n";
  expect_invalid("le.stl", utf16_le(stl), "looks like UTF-16 text without a byte-order mark, not an STL");
  expect_invalid("be.stl", utf16_be(stl), "looks like UTF-16 text without a byte-order mark, not an STL");
  const std::string obj = kTriangleObj + "f 1 2 3\n";
  expect_invalid("le.obj", utf16_le(obj), "looks like UTF-16 text without a byte-order mark, not OBJ text");
  expect_invalid("be.obj", utf16_be(obj), "looks like UTF-16 text without a byte-order mark, not OBJ text");
}

// A coordinate past float range names its line and value (it said "vertex
// index out of range": OpenMesh drops the line).
TEST_F(BadInput, ObjCoordinateOutOfFloatRange) {
  expect_invalid("big.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n",
                 "line 2: vertex coordinate '1e39' is out of float range");
  expect_invalid("small.obj", "v 0 0 0\nv 1 -4e38 0\nv 0 1 0\nf 1 2 3\n",
                 "line 2: vertex coordinate '-4e38' is out of float range");
}

// File content quoted in a message is escaped: a binary token's escape
// sequences never reach the terminal raw.
TEST_F(BadInput, QuotedFileContentIsEscaped) {
  const std::string obj = kTriangleObj + "f 1 2 \x1b[31mRED\xff\n";
  expect_invalid("escape.obj", obj, "line 4: face corner '\\x1b[31mRED\\xff' has no vertex index");
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 \x1b]0;title\x07 0\n0 1 0\n3 0 1 2\n";
  expect_invalid("escape.off", off, "'\\x1b]0;title\\x07'");
  CliRun r = run("bake " + in_dir + "/escape.obj -o " + out_dir + "/out.ply -q");
  for (char c : r.err) EXPECT_TRUE(c == '\n' || (uint8_t(c) >= 0x20 && uint8_t(c) < 0x7f)) << r.err;
}

TEST_F(BadInput, NotARegularReadableFile) {
  std::string folder = in_dir + "/folder.ply";
  ASSERT_EQ(::mkdir(folder.c_str(), 0755), 0);
  expect_clean_failure("bake " + folder + " -o " + out_dir + "/out.ply", 2, folder, "is a directory");
  // A device and a FIFO (with a writer waiting) are refused at once, not read
  // as "file is empty" or forever (/dev/zero).
  expect_clean_failure("bake /dev/zero -o " + out_dir + "/out.ply", 2, "/dev/zero", "is a device, not a mesh file");
  std::string fifo = in_dir + "/fifo.obj";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::string writer = "(timeout 20 sh -c 'printf \"" + std::string("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 3\\n") +
                       "\" > " + fifo + "' &)";
  ASSERT_EQ(std::system(writer.c_str()), 0);
  expect_clean_failure("bake " + fifo + " -o " + out_dir + "/out.ply", 2, fifo, "is a pipe (FIFO), not a mesh file");
  std::system(("timeout 5 cat " + fifo + " > /dev/null").c_str());  // let the writer go
  std::string through_file = input("plain.obj", kTriangleObj + "f 1 2 3\n") + "/mesh.obj";
  expect_clean_failure("bake " + through_file + " -o " + out_dir + "/out.ply", 2, through_file, "no such file");
  if (::geteuid() != 0) {  // root reads anything
    std::string locked = input("locked.obj", kTriangleObj + "f 1 2 3\n");
    ::chmod(locked.c_str(), 0);
    expect_clean_failure("bake " + locked + " -o " + out_dir + "/out.ply", 2, locked, "cannot be opened");
    ::chmod(locked.c_str(), 0644);
  }
}

TEST_F(BadInput, UnwritableOutputs) {
  std::string in = input("t.obj", kTriangleObj + "f 1 2 3\n");
  std::string out = out_dir + "/o.ply";
  std::string folder = dir + "/folder.ply";
  ASSERT_EQ(::mkdir(folder.c_str(), 0755), 0);
  expect_clean_failure("bake " + in + " -o " + folder, 2, folder, "is a directory", in);
  std::string not_a_folder = in + "/o.ply";
  expect_clean_failure("bake " + in + " -o " + not_a_folder, 2, not_a_folder, "does not exist", in);
  // A report that cannot be written fails the bake before it starts: no mesh either.
  std::string report = dir + "/no/such/folder/r.json";
  expect_clean_failure("bake " + in + " -o " + out + " --report " + report, 2, report, "does not exist", in);
  if (::geteuid() != 0) {  // root writes anywhere
    ::chmod(out_dir.c_str(), 0555);
    expect_clean_failure("bake " + in + " -o " + out, 2, out, "not writable", in);
    ::chmod(out_dir.c_str(), 0755);
  }
}

TEST_F(BadInput, AbsurdCountsInHeaders) {
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  auto ascii_ply = [&](const std::string& vertices, const std::string& faces) {
    return "ply\nformat ascii 1.0\nelement vertex " + vertices +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
           "\nproperty list uchar int vertex_indices\nend_header\n" + body;
  };
  // These used to hang OpenMesh's header parser (minutes, gigabytes).
  expect_invalid("vertices_1e12.ply", ascii_ply("1000000000000", "1"), "claims 1000000000000 entries");
  expect_invalid("faces_1e12.ply", ascii_ply("3", "1000000000000"), "claims 1000000000000 entries");
  expect_invalid("count_word.ply", ascii_ply("many", "1"), "not a number");
  // This one crashed OpenMesh's header parser (found by fuzz/fuzz_load_bake).
  expect_invalid("property_first.ply", "ply\nformat ascii 1.0\nproperty float x\nelement face 1\nend_header\n3 0 1 2\n",
                 "a property before any element");
  // An unknown keyword or type made it loop forever (found by fuzz/fuzz_load_bake).
  // A line without a keyword is now a comment to aobox's own reader (issue 18).
  expect_invalid("bad_keyword.ply", "ply\nformat ascii 1.0\nelement vertex 3\npro`erty float x\nend_header\n",
                 "PLY element 'vertex' has no x, y and z properties");
  expect_invalid("bad_version.ply",
                 "ply\nformat ascii \xcd\xcd"
                 "1.0\nelement vertex 3\nend_header\n",
                 "format line is not 'format ascii 1.0'");
  expect_invalid("long_version.ply",
                 "ply\nformat ascii 1" + std::string(90, '3') + ".0\nelement vertex 3\nend_header\n",
                 "format line is not 'format ascii 1.0'");
  expect_invalid("extra_word.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float z ny\nend_header\n",
                 "property line has 4 words");
  expect_invalid("bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty real x\nend_header\n",
                 "property type 'real' is not a PLY type");
  expect_invalid("vertices_4e9.ply", binary_ply(kThreeVertices, face_record({0, 1, 2}), "4000000000"),
                 "claims 4000000000 entries");
  expect_invalid("vertices_300.ply", ascii_ply("300", "1"), "claims 300 entries");
  expect_invalid("vertices_1e12.off", "OFF\n1000000000000 1 0\n" + body, "of 1000000000000 vertices (truncated)");
  expect_invalid("faces_1e12.off", "OFF\n3 1000000000000 0\n" + body, "of 1000000000000 faces (truncated)");
  expect_invalid("triangles_4e9.stl", binary_stl(4000000000u, 1), "claims 4000000000 triangles");
}

TEST_F(BadInput, AbsurdFaceLengths) {
  // A face claiming -1 (read as 4294967295) or 1e8 vertices: OpenMesh's
  // readers grew a vector to gigabytes (found by fuzz/fuzz_load_bake).
  const std::string vertices = "0 0 0\n1 0 0\n0 1 0\n";
  expect_invalid("minus_one.off", "OFF\n3 1 0\n" + vertices + "-1 0 1 2\n",
                 "face 0 has vertex count '-1', not a count");
  expect_invalid("huge.off", "OFF\n3 1 0\n" + vertices + "100000000 0 1 2\n",
                 "face 0 claims 100000000 vertices, the file ends after 3");
  expect_invalid("glued.off", "OFF\n3 1 0\n" + vertices + "3 0 1 2-1\n",
                 "face 0 has vertex index '2-1', not a whole number");
  std::string int_lists = kPlyAsciiHeader;
  int_lists.replace(int_lists.find("list uchar int"), 14, "list int int");
  expect_invalid("minus_one.ply", int_lists + vertices + "-1 0 1 2\n", "has a list of -1 entries");
  std::string binary = binary_ply(kThreeVertices, ints({-1, 0, 1, 2}));
  binary.replace(binary.find("list uchar int"), 14, "list int int");
  expect_invalid("minus_one_bin.ply", binary, "has a list of -1 entries");
  binary = binary_ply(kThreeVertices, ints({100000000, 0, 1, 2}));
  binary.replace(binary.find("list uchar int"), 14, "list int int");
  expect_invalid("huge_bin.ply", binary, "has a list of 100000000 entries");
}

TEST_F(BadInput, IndicesOutOfRange) {
  expect_invalid("range_bin.ply", binary_ply(kThreeVertices, face_record({0, 1, 3})), "out of range");
  expect_invalid("negative_bin.ply", binary_ply(kThreeVertices, face_record({0, 1, -1})), "out of range");
  expect_invalid("zero.obj", kTriangleObj + "f 0 1 2\n", "face corner '0' has no vertex index");
  // A corner without a vertex index aborted aobox inside OpenMesh (an
  // assertion; found by fuzz/fuzz_load_bake).
  expect_invalid("no_index.obj", kTriangleObj + "f /1 2 3\n", "face corner '/1' has no vertex index");
  expect_invalid("word_index.obj", kTriangleObj + "f 1 2 x\n", "face corner 'x' has no vertex index");
  expect_invalid("form_feed.obj", kTriangleObj + "f\f/1 2 3\n", "face corner '/1' has no vertex index");
  expect_invalid("relative.obj", kTriangleObj + "f -5 -6 -7\n", "out of range");
  expect_invalid("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n", "out of range");
  expect_invalid("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "out of range");
}

TEST_F(BadInput, NonFiniteCoordinates) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  expect_invalid("nan_bin.ply", binary_ply(floats({0, 0, 0, nan, 0, 0, 0, 1, 0}), face_record({0, 1, 2})),
                 "vertex 1 has a non-finite coordinate");
  expect_invalid("inf_bin.ply", binary_ply(floats({0, 0, 0, 1, 0, 0, 0, -inf, 0}), face_record({0, 1, 2})),
                 "vertex 2 has a non-finite coordinate");
  expect_invalid("nan.ply", kPlyAsciiHeader + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "'nan' is not a finite number");
  expect_invalid("inf.off", "OFF\n3 1 0\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n", "'inf' is not a finite number");
  expect_invalid("overflow.obj", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite coordinate (1e999)");
  expect_invalid("minus_inf.obj", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", "non-finite coordinate (-inf)");
  expect_invalid("inf_bin.stl", binary_stl(1, 1, inf), "triangle 0 has a non-finite vertex coordinate");
  expect_invalid("nan_ascii.stl",
                 "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\n"
                 "endloop\nendfacet\nendsolid x\n",
                 "line 5: vertex coordinate 'nan' is not a finite number");
}

// Meshes the unit frame cannot represent (issue 17, mesh/unit_frame.h), by
// every baking command; the fuzz finding of all vertices at one point among them.
TEST_F(BadInput, UnrepresentableMeshes) {
  const std::string one_point = slurp(std::string(AOBOX_SOURCE) + "/fuzz/corpus/regression_obj_one_point.obj");
  expect_invalid("one_point.obj", one_point, "every vertex the faces use is at one point");
  expect_invalid("one_point_1e30.obj", "v 1e30 -2 3\nv 1e30 -2 3\nv 1e30 -2 3\nf 1 2 3\n", "at one point");
  // Coordinates whose extent overflows double cannot be read (the readers
  // keep float): tests/test_contact_and_scale.cpp, Scale.UnrepresentableMeshesAreRefused.
  expect_invalid("far_vertex.obj", kTriangleObj + "v 1e31 0 0\nf 1 2 3\n", "times the mesh's size from its faces");
  std::string path = input("point.obj", one_point);
  expect_clean_failure("bake " + path + " -o " + out_dir + "/o.ply --method cache -q", 3, path, "at one point", path);
  expect_clean_failure("bake " + path + " -o " + out_dir + "/o.exr --texels 16 --unwrap -q", 3, path, "at one point",
                       path);
  expect_clean_failure("sweep " + path + " -o " + out_dir + "/s --quick -q", 3, path, "at one point", path);
}

// A cube at +-2.8e38 (its diagonal over FLT_MAX) with a triangle inside, as a
// binary STL (the other fuzz finding): baked, the inside dark, no warning.
TEST_F(BadInput, HugeCoordinatesBake) {
  std::string path = std::string(AOBOX_SOURCE) + "/fuzz/corpus/regression_stl_near_flt_max.stl";
  for (const char* method : {"mc", "cache"}) {
    SCOPED_TRACE(method);
    std::string out = out_dir + "/huge_" + method + ".ply";
    CliRun r = run("bake " + path + " -o " + out + " --ascii -q --method " + method);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // ascii PLY: x y z nx ny nz ao r g b per vertex; the inner triangle's
    // vertices (|x| < 2e38) read 0, the cube's corners 1.
    std::string ply = slurp(out);
    size_t body = ply.find("end_header\n");
    ASSERT_NE(body, std::string::npos);
    size_t count_at = ply.find("element vertex ");
    ASSERT_NE(count_at, std::string::npos);
    const int vertices = std::atoi(ply.c_str() + count_at + 15);
    std::istringstream in(ply.substr(body + 11));
    int inner = 0, outer = 0;
    for (int v = 0; v < vertices; ++v) {
      double x, y, z, nx, ny, nz, ao;
      int cr, cg, cb;
      ASSERT_TRUE(in >> x >> y >> z >> nx >> ny >> nz >> ao >> cr >> cg >> cb) << ply.substr(0, 2000);
      if (std::fabs(x) < 2e38) {
        EXPECT_EQ(ao, 0.0) << "inner vertex " << v;
        ++inner;
      } else {
        EXPECT_GT(ao, 0.98) << "corner " << v;
        EXPECT_NEAR(std::fabs(x) / 2.8e38, 1.0, 1e-6) << "positions are written as read";
        ++outer;
      }
    }
    EXPECT_GE(inner, 3);
    EXPECT_GE(outer, 8);
  }
}

TEST_F(BadInput, FacesWithFewerThanThreeVertices) {
  expect_invalid("two.obj", kTriangleObj + "f 1 2\n", "line 4: face has 2 vertices");
  expect_invalid("one.obj", kTriangleObj + "f 1 2 3\nf 3\n", "line 5: face has 1 vertices");
  expect_invalid("two.ply", kPlyAsciiHeader + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0 has 2 vertices");
  expect_invalid("none_bin.ply", binary_ply(kThreeVertices, face_record({})), "face 0 has 0 vertices");
  expect_invalid("two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "face 0 has 2 vertices");
}

TEST_F(BadInput, OptionsOutOfRange) {
  std::string in = input("t.obj", kTriangleObj + "f 1 2 3\n");
  std::string bake = "bake " + in + " -o " + out_dir + "/o.ply ";
  struct Option {
    std::string args, names;
  };
  for (const Option& o : std::vector<Option>{{"--rays -1", "--rays"},
                                             {"--rays 1048577", "--rays"},
                                             {"--rays many", "--rays"},
                                             {"--distance -5%", "--distance"},
                                             {"--distance 0", "--distance"},
                                             {"--distance nan", "--distance"},
                                             {"--distance 5%%", "--distance"},
                                             {"--box-size 1000", "--box-size"},
                                             {"--method cache --box-size 1000", "--box-size"},
                                             {"--buffer-res 100", "--buffer-res"},
                                             {"--cell-rays 0", "--cell-rays"},
                                             {"--subdivide 20", "--subdivide"},
                                             {"--subdivide -1", "--subdivide"},
                                             {"--method MC", "--method"},
                                             {"--method cache --quality best", "--quality"},
                                             {"--threads -1", "--threads"},
                                             {"--subdivide 1 --max-faces 0", "--max-faces"},
                                             {"--subdivide 1 --scheme magic", "--scheme"},
                                             {"--frobnicate", "--frobnicate"}})
    expect_clean_failure(bake + o.args, 1, o.names, "", in);
}

TEST_F(BadInput, InfoOnBadInput) {
  std::string big = input("vertices_1e12.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\nend_header\n");
  expect_clean_failure("info " + big, 3, big, "claims 1000000000000 entries", big);
  std::string random = input("random.stl", std::string(300, '\x7f'));
  expect_clean_failure("info " + random, 3, random, "", random);
}

// Issue 18: outputs that wrote over each other with exit 0. Refused before
// anything is read, under any spelling of the path, with nothing left behind.
TEST_F(BadInput, OutputsNamingTheSameFile) {
  std::string in = input("t.obj", kTriangleObj + "f 1 2 3\n");
  std::string out = out_dir + "/o.ply";
  expect_clean_failure("bake " + in + " -o " + out + " --report " + out, 1, out, "--report and -o name the same file",
                       in);
  expect_clean_failure("bake " + in + " -o " + out + " --report " + out_dir + "/../out/./o.ply", 1, "o.ply",
                       "name the same file", in);
  expect_clean_failure("bake " + in + " -o " + out + " --method cache --cache-view " + out, 1, out,
                       "--cache-view and -o name the same file", in);
  std::string view = out_dir + "/v.ply";
  expect_clean_failure("bake " + in + " -o " + out + " --method cache --cache-view " + view + " --report " + view, 1,
                       view, "--report and --cache-view name the same file", in);
  // And when the output already exists: it is left as it was.
  aobox::test::write_text(out, "keep");
  CliRun r = run("bake " + in + " -o " + out + " --report " + out + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(slurp(out), "keep");
}

TEST_F(BadInput, CacheViewWithTexelsIsAUsageError) {
  std::string in = input("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  expect_clean_failure(
      "bake " + in + " -o " + out_dir + "/o.exr --texels 8 --method cache --cache-view " + out_dir + "/v.ply", 1, "",
      "--cache-view colours a vertex bake's mesh; with --texels there is none", in);
}

TEST_F(BadInput, AsciiStlCutMidFacet) {
  const std::string facet =
      "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  std::string whole = "solid t\n" + facet + facet + "endsolid t\n";
  std::string cut = whole.substr(0, whole.rfind("vertex 0 1 0"));
  expect_invalid("cut_mid_facet.stl", cut, "ends inside a facet after 1 whole facets (truncated)");
  expect_invalid("no_endsolid.stl", "solid t\n" + facet, "ends without endsolid after 1 whole facets (truncated)");
}

TEST_F(BadInput, OutputLimitsCheckedBeforeTheBake) {
  // One polygon of 100 000 corners: PLY counts a face's corners in a uchar.
  // At 65536 rays a vertex the bake would take minutes, so a failure within
  // the test's time shows the check comes first.
  std::string obj;
  std::string face = "f";
  for (int k = 0; k < 100000; ++k) {
    double t = 2 * M_PI * k / 100000;
    obj += "v " + std::to_string(std::cos(t)) + " " + std::to_string(std::sin(t)) + " 0\n";
    face += " " + std::to_string(k + 1);
  }
  std::string in = input("disc.obj", obj + face + "\n");
  expect_clean_failure("bake " + in + " -o " + out_dir + "/o.ply --rays 65536", 2, out_dir + "/o.ply",
                       "face 0 has 100000 corners, PLY faces have at most 255 (write .obj instead)", in);
}

TEST_F(BadInput, NanNormalsInPlyReplacedWithAWarning) {
  std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n"
      "0 0 0 0 0 1\n1 0 0 nan nan nan\n0 1 0 0 0 1\n3 0 1 2\n";
  std::string in = input("nan_normals.ply", ply);
  std::string out = out_dir + "/o.ply";
  CliRun r = run("bake " + in + " -o " + out + " --rays 4");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("aobox warning: " + in + ": 1 unusable file normal replaced by a computed one"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(aobox::test::file_exists(out));
  EXPECT_EQ(slurp(in), ply);
}
