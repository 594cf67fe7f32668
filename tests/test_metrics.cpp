// Error metrics on synthetic differences with exact answers, the error colour
// ramp at its stops, and baked values read back from the files `aobox bake`
// writes (PLY binary and ascii, OBJ) with their errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/error.h"
#include "mesh/mesh_check.h"
#include "metrics/baked_values.h"
#include "metrics/error_metrics.h"
#include "output/colour_ramp.h"
#include "output/mesh_writer.h"
#include "scenes.h"

namespace {

using aobox::compute_error_metrics;
using aobox::ErrorMetrics;

// 0, 1/64, 2/64, ...: exactly representable, so float arithmetic is exact.
std::vector<float> ramp_values(size_t n) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = float(i % 64) / 64.0f;
  return v;
}

TEST(ErrorMetrics, IdenticalInputsGiveZeros) {
  std::vector<float> a = ramp_values(1000);
  ErrorMetrics m = compute_error_metrics(a, a);
  EXPECT_EQ(m.count, 1000u);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.mae, 0.0);
  EXPECT_EQ(m.mean_signed, 0.0);
  EXPECT_EQ(m.p95_abs, 0.0);
  EXPECT_EQ(m.p99_abs, 0.0);
  EXPECT_EQ(m.max_abs, 0.0);
  EXPECT_EQ(m.over_threshold, 0u);
}

TEST(ErrorMetrics, ConstantOffsetIsEveryMetric) {
  // Dyadic offset: every error is exactly 0.125.
  std::vector<float> ref = ramp_values(500), test = ref;
  for (float& t : test) t += 0.125f;
  ErrorMetrics m = compute_error_metrics(ref, test);
  EXPECT_DOUBLE_EQ(m.rmse, 0.125);
  EXPECT_DOUBLE_EQ(m.mae, 0.125);
  EXPECT_DOUBLE_EQ(m.mean_signed, 0.125);
  EXPECT_DOUBLE_EQ(m.p95_abs, 0.125);
  EXPECT_DOUBLE_EQ(m.p99_abs, 0.125);
  EXPECT_DOUBLE_EQ(m.max_abs, 0.125);
  EXPECT_EQ(m.over_threshold, 500u);

  // 0.1 is not a float: the metrics agree with it to float precision.
  for (size_t i = 0; i < test.size(); ++i) test[i] = ref[i] - 0.1f;
  m = compute_error_metrics(ref, test);
  EXPECT_NEAR(m.rmse, 0.1, 1e-7);
  EXPECT_NEAR(m.mae, 0.1, 1e-7);
  EXPECT_NEAR(m.max_abs, 0.1, 1e-7);
  EXPECT_NEAR(m.mean_signed, -0.1, 1e-7);  // test darker than reference: negative
  EXPECT_NEAR(m.p95_abs, 0.1, 1e-7);
}

TEST(ErrorMetrics, SignedErrorsCancelInTheMeanOnly) {
  std::vector<float> ref(100, 0.5f), test(100);
  for (size_t i = 0; i < 100; ++i) test[i] = i % 2 ? 0.75f : 0.25f;
  ErrorMetrics m = compute_error_metrics(ref, test);
  EXPECT_DOUBLE_EQ(m.mean_signed, 0.0);
  EXPECT_DOUBLE_EQ(m.mae, 0.25);
  EXPECT_DOUBLE_EQ(m.rmse, 0.25);
}

TEST(ErrorMetrics, OneOutlierShowsInMaxNotInPercentiles) {
  // 100 points, one off by 0.5: nearest rank 99 of 100 is still an exact point.
  std::vector<float> ref(100, 0.25f), test = ref;
  test[37] = 0.75f;
  ErrorMetrics m = compute_error_metrics(ref, test);
  EXPECT_EQ(m.p95_abs, 0.0);
  EXPECT_EQ(m.p99_abs, 0.0);
  EXPECT_EQ(m.max_abs, 0.5);
  EXPECT_EQ(m.max_abs_index, 37u);
  EXPECT_DOUBLE_EQ(m.mae, 0.005);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(0.25 / 100));
  EXPECT_DOUBLE_EQ(m.mean_signed, 0.005);
  EXPECT_EQ(m.over_threshold, 1u);
  EXPECT_DOUBLE_EQ(m.over_threshold_fraction(), 0.01);

  // Two outliers: the 99th of 100 sorted errors is one of them.
  test[80] = 0.0f;  // -0.25
  m = compute_error_metrics(ref, test);
  EXPECT_EQ(m.p95_abs, 0.0);
  EXPECT_EQ(m.p99_abs, 0.25);
  EXPECT_EQ(m.max_abs, 0.5);
  EXPECT_DOUBLE_EQ(m.mean_signed, 0.0025);
}

TEST(ErrorMetrics, PercentilesUseNearestRank) {
  // |e| = 1/1024 .. 1000/1024 (exact), shuffled: p95 is the 950th, p99 the 990th.
  size_t n = 1000;
  std::vector<float> ref(n, 0.0f), test(n);
  for (size_t i = 0; i < n; ++i) test[(i * 7919) % n] = float(i + 1) / 1024.0f;
  ErrorMetrics m = compute_error_metrics(ref, test);
  EXPECT_EQ(m.p95_abs, 950.0 / 1024.0);
  EXPECT_EQ(m.p99_abs, 990.0 / 1024.0);
  EXPECT_EQ(m.max_abs, 1000.0 / 1024.0);
  EXPECT_DOUBLE_EQ(m.mae, 1001.0 / 2.0 / 1024.0);
  // Threshold is strict: 0.5 = 512/1024 itself does not count.
  aobox::ErrorMetricOptions options;
  options.threshold = 0.5;
  m = compute_error_metrics(ref, test, {}, options);
  EXPECT_EQ(m.over_threshold, 1000u - 512u);
  EXPECT_EQ(m.threshold, 0.5);
}

TEST(ErrorMetrics, MaskSelectsPoints) {
  std::vector<float> ref(10, 0.5f), test = ref;
  test[2] = 1.0f;   // masked out
  test[5] = 0.25f;  // kept
  std::vector<uint8_t> mask(10, 1);
  mask[2] = 0;
  mask[9] = 0;
  ErrorMetrics m = compute_error_metrics(ref, test, mask);
  EXPECT_EQ(m.count, 8u);
  EXPECT_EQ(m.max_abs, 0.25);
  EXPECT_EQ(m.max_abs_index, 5u);
  EXPECT_DOUBLE_EQ(m.mean_signed, -0.25 / 8);
  EXPECT_DOUBLE_EQ(m.rmse, std::sqrt(0.0625 / 8));

  std::vector<uint8_t> none(10, 0);
  m = compute_error_metrics(ref, test, none);
  EXPECT_EQ(m.count, 0u);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.max_abs, 0.0);
}

TEST(ErrorMetrics, NonFiniteValuesAreCountedAndLeftOut) {
  std::vector<float> ref(4, 0.5f), test = ref;
  test[1] = NAN;
  ref[3] = INFINITY;
  test[0] = 0.75f;
  ErrorMetrics m = compute_error_metrics(ref, test);
  EXPECT_EQ(m.count, 2u);
  EXPECT_EQ(m.non_finite, 2u);
  EXPECT_EQ(m.max_abs, 0.25);
  EXPECT_TRUE(std::isfinite(m.rmse));
}

TEST(ErrorMetrics, SizeMismatchThrows) {
  std::vector<float> a(3, 0.0f), b(4, 0.0f);
  try {
    compute_error_metrics(a, b);
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    EXPECT_EQ(e.code(), aobox::ErrorCode::invalid_input);
  }
  EXPECT_THROW(compute_error_metrics(a, a, std::vector<uint8_t>(2, 1)), aobox::Error);
  EXPECT_THROW(aobox::signed_errors(a, b), aobox::Error);
}

TEST(ErrorMetrics, SignedErrorsAreTestMinusReference) {
  std::vector<float> e = aobox::signed_errors({0.5f, 0.25f}, {0.75f, 0.0f});
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], 0.25f);
  EXPECT_EQ(e[1], -0.25f);
}

TEST(ColourRamp, StopsAndClamping) {
  using aobox::Rgb8;
  EXPECT_EQ(aobox::error_ramp_colour(0.0, 0.05), (Rgb8{0x31, 0x36, 0x95}));
  EXPECT_EQ(aobox::error_ramp_colour(0.025, 0.05), (Rgb8{0xff, 0xff, 0xbf}));
  EXPECT_EQ(aobox::error_ramp_colour(-0.025, 0.05), (Rgb8{0xff, 0xff, 0xbf}));  // by |error|
  EXPECT_EQ(aobox::error_ramp_colour(0.05, 0.05), (Rgb8{0xa5, 0x00, 0x26}));
  EXPECT_EQ(aobox::error_ramp_colour(3.0, 0.05), (Rgb8{0xa5, 0x00, 0x26}));
  EXPECT_EQ(aobox::error_ramp_colour(NAN, 0.05), (Rgb8{0xa5, 0x00, 0x26}));
  // Half-way between the first two stops.
  Rgb8 c = aobox::error_ramp_colour(0.125, 1.0);
  EXPECT_EQ(c, (Rgb8{uint8_t(std::lround((0x31 + 0x74) / 2.0)), uint8_t(std::lround((0x36 + 0xad) / 2.0)),
                     uint8_t(std::lround((0x95 + 0xd1) / 2.0))}));
}

// --- Reading bakes back ---------------------------------------------------------

class BakedValues : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("baked");
  aobox::Mesh mesh = aobox::test::sphere(1.0, 2);
  std::vector<float> values() const {
    std::vector<float> v(mesh.vertex_count());
    for (size_t i = 0; i < v.size(); ++i) v[i] = float(std::sin(double(i)) * 0.5 + 0.5);
    return v;
  }
  std::string bake(const std::string& name, const std::vector<float>& ao, bool ascii = false) {
    aobox::MeshWriteOptions options;
    options.ascii = ascii;
    std::string path = dir + "/" + name;
    aobox::write_baked_mesh(path, mesh, aobox::vertex_normals(mesh), ao, options);
    return path;
  }
};

TEST_F(BakedValues, PlyRoundTripsExactly) {
  for (bool ascii : {false, true}) {
    std::vector<float> ao = values();
    aobox::BakedMesh b = aobox::read_baked_accessibility(bake(ascii ? "a.ply" : "b.ply", ao, ascii));
    ASSERT_EQ(b.mesh.vertex_count(), mesh.vertex_count());
    EXPECT_EQ(b.mesh.face_count(), mesh.face_count());
    ASSERT_EQ(b.accessibility.size(), ao.size());
    for (size_t i = 0; i < ao.size(); ++i) {
      if (ascii)
        EXPECT_NEAR(b.accessibility[i], ao[i], 1e-6) << i;  // the ascii writer prints 7 digits
      else
        EXPECT_EQ(b.accessibility[i], ao[i]) << i;
    }
  }
}

TEST_F(BakedValues, ObjRoundTripsToSixDecimals) {
  std::vector<float> ao = values();
  aobox::BakedMesh b = aobox::read_baked_accessibility(bake("c.obj", ao));
  ASSERT_EQ(b.accessibility.size(), ao.size());
  for (size_t i = 0; i < ao.size(); ++i) EXPECT_NEAR(b.accessibility[i], ao[i], 5e-7) << i;
}

TEST_F(BakedValues, NegativeValuesSurviveInPly) {
  std::vector<float> e(mesh.vertex_count(), -0.25f);
  aobox::BakedMesh b = aobox::read_baked_accessibility(bake("neg.ply", e));
  EXPECT_EQ(b.accessibility.front(), -0.25f);
}

TEST_F(BakedValues, MissingAoNamesTheFile) {
  std::string path = dir + "/plain.ply";
  aobox::test::write_text(path,
                          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  try {
    aobox::read_baked_accessibility(path);
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    EXPECT_EQ(e.code(), aobox::ErrorCode::invalid_input);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'ao'"), std::string::npos) << e.what();
  }
  // An OBJ without vertex colours.
  std::string obj = dir + "/plain.obj";
  aobox::test::write_obj(obj, mesh);
  try {
    aobox::read_baked_accessibility(obj);
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    EXPECT_EQ(e.code(), aobox::ErrorCode::invalid_input);
    EXPECT_NE(std::string(e.what()).find(obj), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos) << e.what();
  }
}

TEST_F(BakedValues, AoOfAnyScalarTypeAndNotAList) {
  std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  std::string tail = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string as_double = dir + "/double.ply";
  aobox::test::write_text(as_double,
                          head + "property double ao\n" + tail + "0 0 0 0.25\n1 0 0 0.5\n0 1 0 1\n3 0 1 2\n");
  aobox::BakedMesh b = aobox::read_baked_accessibility(as_double);
  EXPECT_EQ(b.accessibility, (std::vector<float>{0.25f, 0.5f, 1.0f}));

  std::string as_list = dir + "/list.ply";
  aobox::test::write_text(
      as_list, head + "property list uchar float ao\n" + tail + "0 0 0 1 0.25\n1 0 0 1 0.5\n0 1 0 1 1\n3 0 1 2\n");
  // OpenMesh's ascii reader loses its place on a vertex list property; either
  // way the file is refused as invalid input, never read as values.
  try {
    aobox::read_baked_accessibility(as_list);
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    EXPECT_EQ(e.code(), aobox::ErrorCode::invalid_input);
    EXPECT_NE(std::string(e.what()).find(as_list), std::string::npos) << e.what();
  }

  std::vector<float> ao(mesh.vertex_count(), 0.5f);
  ao[7] = NAN;
  try {
    aobox::read_baked_accessibility(bake("nan.ply", ao));
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 7"), std::string::npos) << e.what();
  }
}

TEST_F(BakedValues, VertexCountMismatchNamesBothFiles) {
  aobox::Mesh other = aobox::test::sphere(1.0, 1);
  try {
    aobox::require_same_vertex_count("a.ply", mesh, "b.ply", other);
    FAIL() << "no error";
  } catch (const aobox::Error& e) {
    std::string m = e.what();
    EXPECT_EQ(e.code(), aobox::ErrorCode::invalid_input);
    EXPECT_NE(m.find("a.ply has " + std::to_string(mesh.vertex_count())), std::string::npos) << m;
    EXPECT_NE(m.find("b.ply has " + std::to_string(other.vertex_count())), std::string::npos) << m;
  }
  EXPECT_NO_THROW(aobox::require_same_vertex_count("a.ply", mesh, "b.ply", mesh));
  EXPECT_EQ(aobox::max_vertex_distance(mesh, mesh), 0.0);
}

}  // namespace
