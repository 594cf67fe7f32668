#include <gtest/gtest.h>

#include <cmath>

#include "core/sampling.h"

using namespace aobox;

TEST(Sampling, CosineHemisphereMoments) {
  // Under the cosine density, E[z] = 2/3 and E[z^2] = 1/2; all z >= 0, |d| = 1.
  const uint32_t k = 4096;
  double sz = 0, sz2 = 0;
  for (uint32_t i = 0; i < k; ++i) {
    float u, v;
    rotated_hammersley(i, k, 0.3f, 0.7f, u, v);
    Vec3f d = cosine_hemisphere(u, v);
    ASSERT_GE(d.z, 0.0f);
    ASSERT_NEAR(length(d), 1.0f, 1e-5f);
    sz += d.z;
    sz2 += d.z * d.z;
  }
  EXPECT_NEAR(sz / k, 2.0 / 3.0, 2e-3);
  EXPECT_NEAR(sz2 / k, 0.5, 2e-3);
}

TEST(Sampling, ConeFractionMatchesClosedForm) {
  // P(z >= c) = 1 - c^2 for cosine-distributed directions.
  const uint32_t k = 1024;
  for (float c : {0.2f, 0.5f, 0.8f}) {
    uint32_t inside = 0;
    for (uint32_t i = 0; i < k; ++i) {
      float u, v;
      rotated_hammersley(i, k, 0.11f, 0.52f, u, v);
      inside += cosine_hemisphere(u, v).z >= c;
    }
    EXPECT_NEAR(double(inside) / k, 1.0 - c * c, 0.01) << c;
  }
}

TEST(Sampling, HammersleyInUnitSquare) {
  for (uint32_t i = 0; i < 1000; ++i) {
    float u, v;
    rotated_hammersley(i, 1000, 0.999f, 0.999f, u, v);
    EXPECT_GE(u, 0.0f);
    EXPECT_LT(u, 1.0f);
    EXPECT_GE(v, 0.0f);
    EXPECT_LT(v, 1.0f);
  }
}

TEST(Sampling, OrthonormalBasis) {
  for (Vec3f n : {Vec3f{0, 0, 1}, Vec3f{0, 0, -1}, Vec3f{1, 0, 0}, normalize_or_zero(Vec3f{1, -2, 0.3f})}) {
    Vec3f t, b;
    orthonormal_basis(n, t, b);
    EXPECT_NEAR(dot(t, n), 0, 1e-6);
    EXPECT_NEAR(dot(b, n), 0, 1e-6);
    EXPECT_NEAR(dot(t, b), 0, 1e-6);
    EXPECT_NEAR(length(t), 1, 1e-6);
    EXPECT_NEAR(length(b), 1, 1e-6);
  }
}

TEST(Sampling, HashStreamIsDeterministic) {
  HashStream a(42), b(42), c(43);
  float x = a.next();
  EXPECT_EQ(x, b.next());
  EXPECT_NE(x, c.next());
}
