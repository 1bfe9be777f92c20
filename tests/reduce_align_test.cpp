// align_vectors (Kabsch) and Umeyama on every backend against the long-double oracle
// (tests/support/reduce_oracle.hpp: SciPy 1.10's formulas, Eigen's umeyama in long double) and
// known answers: a rotated copy gives back the rotation.
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "support/gpu_environment.hpp"
#include "support/reduce_oracle.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::test {
namespace {

constexpr long double kEps = 0x1p-24L;

class AlignTest : public BackendTest {};
INSTANTIATE_TEST_SUITE_P(Backends, AlignTest,
                         ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu), backendName);

LMat3 rowMajor(const std::array<double, 9>& m) {
  LMat3 r;
  r << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return r;
}

LMat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<long double> g;
  Eigen::Quaternion<long double> q(g(rng), g(rng), g(rng), g(rng));
  return q.normalized().toRotationMatrix();
}

glm::vec3 apply(const LMat3& r, const glm::vec3& v, long double scale = 1) {
  const LVec3 o = scale * r * LVec3(v.x, v.y, v.z);
  return glm::vec3(static_cast<float>(o(0)), static_cast<float>(o(1)), static_cast<float>(o(2)));
}

// Rotation angle error bound from the oracle: ||dB|| <= 3 * 6 eps sum w|a||b|, doubled.
long double kabschBound(const KabschOracle& o) { return 2 * 2 * 18 * kEps * o.magnitude / (o.s(1) + o.s(2)); }

TEST_P(AlignTest, AlignVectorsMatchesTheOracle) {
  std::mt19937 rng(21);
  const std::size_t n = GetParam() == Backend::Cpu ? 300000 : 1000000;
  const LMat3 r = randomRotation(rng);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> uw(0.0f, 3.0f);
  std::vector<glm::vec3> a(n), b(n);
  std::vector<float> w(n);
  for (std::size_t i = 0; i < n; ++i) {
    b[i] = glm::vec3(g(rng), 2.0f * g(rng), 0.5f * g(rng));
    a[i] = apply(r, b[i]) + 0.01f * glm::vec3(g(rng), g(rng), g(rng));
    w[i] = uw(rng);
  }
  const KabschOracle o = kabschOracle(&a[0].x, &b[0].x, 3, n, w);
  const VectorAlignment v = engine().alignVectors(a, b, w);
  const long double err = matrixAngle(rowMajor(v.matrix), o.r);
  const long double bound = kabschBound(o);
  const long double rssdErr = std::fabs(static_cast<long double>(v.rssd) * v.rssd - o.rssd * o.rssd);
  // |rssd^2 - exact| <= 8 eps sum w (|a|^2 + |b|^2) (those sums' entry bound) + 2 * 3 x 6 eps
  // sum w |a||b| (the trace of R^T B, B's entries within 6 eps; vkrot/alignment.hpp).
  const long double sq = o.rssd * o.rssd + 2 * o.s.sum();
  const long double rssdBound = kEps * (8 * sq + 36 * o.magnitude);
  long double sensErr = 0, sensMax = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      sensErr = std::max(sensErr, std::fabs(v.sensitivity[static_cast<std::size_t>(3 * i + j)] - o.sensitivity(i, j)));
      sensMax = std::max(sensMax, std::fabs(o.sensitivity(i, j)));
    }
  }
  std::printf("alignVectors %s n=%zu: angle error %.3Lg rad (bound %.3Lg), rssd^2 error %.3Lg (bound %.3Lg), "
              "sensitivity relative error %.3Lg\n",
              toString(GetParam()), n, err, bound, rssdErr, rssdBound, sensErr / sensMax);
  EXPECT_LE(err, bound);
  EXPECT_LE(rssdErr, rssdBound);
  EXPECT_LE(sensErr, 1e-4L * sensMax);
  EXPECT_FALSE(v.degenerate);
  EXPECT_LE(rotationAngle(toL(v.rotation), [&] {
              const Eigen::Quaternion<long double> q(o.r);
              return LVec4(q.x(), q.y(), q.z(), q.w());
            }()),
            bound);
}

TEST_P(AlignTest, RotatedCopyGivesTheRotation) {
  std::mt19937 rng(22);
  for (std::size_t n : {3u, 64u, 65u, 20000u}) {
    const LMat3 r = randomRotation(rng);
    std::normal_distribution<float> g;
    std::vector<glm::vec4> a(n), b(n);  // the xyzw layout
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 p(g(rng), g(rng), g(rng));
      b[i] = glm::vec4(p, 1.0f);
      a[i] = glm::vec4(apply(r, p), 1.0f);
    }
    const VectorAlignment v = engine().alignVectors(a, b);
    EXPECT_LE(matrixAngle(rowMajor(v.matrix), r), 2e-6L) << n;
    EXPECT_FALSE(v.degenerate);
  }
  // Coplanar vectors (rank 2) still fix the rotation.
  const LMat3 r = randomRotation(rng);
  std::vector<glm::vec3> a, b;
  for (float x : {1.0f, -2.0f, 0.5f}) {
    b.push_back(glm::vec3(x, 3.0f * x * x - 1.0f, 0.0f));
    a.push_back(apply(r, b.back()));
  }
  const VectorAlignment v = engine().alignVectors(a, b);
  EXPECT_LE(matrixAngle(rowMajor(v.matrix), r), 2e-6L);
  EXPECT_FALSE(v.degenerate);
}

TEST_P(AlignTest, DegenerateCasesAsSciPy) {
  // One pair: the smallest rotation taking b onto a (90 degrees about z here).
  std::vector<glm::vec3> a{{2.0f, 0.0f, 0.0f}}, b{{0.0f, 3.0f, 0.0f}};
  VectorAlignment v = engine().alignVectors(a, b);
  EXPECT_TRUE(v.degenerate);
  LMat3 expect;
  expect << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_LE(matrixAngle(rowMajor(v.matrix), expect), 1e-7L);  // R (0,1,0) = (1,0,0)
  EXPECT_NEAR(v.rssd, std::sqrt(4.0 + 9.0 - 12.0), 1e-6);
  // Collinear sets: R d = the a direction, degenerate.
  std::mt19937 rng(23);
  const LMat3 r = randomRotation(rng);
  const glm::vec3 d = glm::normalize(glm::vec3(1.0f, -2.0f, 0.3f));
  a.clear();
  b.clear();
  for (int i = 1; i <= 100; ++i) {
    b.push_back(static_cast<float>(i % 7 - 3) * d);
    a.push_back(apply(r, b.back()));
  }
  v = engine().alignVectors(a, b);
  EXPECT_TRUE(v.degenerate);
  const glm::vec3 mapped = apply(rowMajor(v.matrix), d);
  EXPECT_LE(glm::length(mapped - apply(r, d)), 1e-6f);
  // A reflection: the SVD's improper solution is fixed (det R = +1) as in SciPy.
  a.clear();
  b.clear();
  std::normal_distribution<float> g;
  for (int i = 0; i < 50; ++i) {
    b.push_back(glm::vec3(g(rng), g(rng), g(rng)));
    a.push_back(glm::vec3(b.back().x, b.back().y, -b.back().z));
  }
  v = engine().alignVectors(a, b);
  const KabschOracle o = kabschOracle(&a[0].x, &b[0].x, 3, a.size(), {});
  EXPECT_NEAR(static_cast<double>(rowMajor(v.matrix).determinant()), 1.0, 1e-12);
  EXPECT_LE(matrixAngle(rowMajor(v.matrix), o.r), kabschBound(o));
  EXPECT_NEAR(v.rssd, static_cast<double>(o.rssd), 1e-4 * static_cast<double>(o.rssd));
  // All zero: identity, degenerate.
  std::vector<glm::vec3> z(5, glm::vec3(0.0f));
  v = engine().alignVectors(z, z);
  EXPECT_TRUE(v.degenerate);
  EXPECT_EQ(v.matrix[0], 1.0);
}

TEST_P(AlignTest, BadInputNamesTheElement) {
  std::vector<glm::vec3> a(300, glm::vec3(1.0f)), b(300, glm::vec3(1.0f));
  std::vector<float> w(300, 1.0f);
  auto message = [&]() -> std::string {
    try {
      (void)engine().alignVectors(a, b, w);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  b[250].y = INFINITY;
  EXPECT_NE(message().find("pair 250"), std::string::npos) << message();
  b[250].y = 1.0f;
  w[3] = -2.0f;
  EXPECT_NE(message().find("weight 3"), std::string::npos) << message();
  std::vector<glm::vec3> shorter(299);
  EXPECT_THROW((void)engine().alignVectors(a, shorter), Error);
  EXPECT_THROW((void)engine().umeyama(a, shorter), Error);
  VectorAlignment v;
  EXPECT_THROW(engine().alignVectorsAsync(a, shorter, {}, v).wait(), Error);
}

// A bad pair or weight inside a whole block (CpuFast: SIMD lanes over 16384-pair blocks), at
// each lane position, named as in a short array; packed xyz and xyzw points.
TEST_P(AlignTest, BadPairInsideABlockIsNamed) {
  const std::size_t n = 2 * 16384 + 3;
  std::vector<glm::vec3> a(n, glm::vec3(1.0f, 2.0f, 3.0f)), b(n, glm::vec3(1.0f, 2.0f, 3.0f));
  std::vector<glm::vec4> a4(n, glm::vec4(1.0f, 2.0f, 3.0f, 0.0f)), b4(n, glm::vec4(1.0f, 2.0f, 3.0f, 0.0f));
  std::vector<float> w(n, 1.0f);
  auto message = [&](bool four) -> std::string {
    try {
      if (four) {
        (void)engine().alignVectors(a4, b4, w);
      } else {
        (void)engine().alignVectors(a, b, w);
      }
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  for (std::size_t bad : {std::size_t{16384}, std::size_t{20001}, std::size_t{20006}, std::size_t{32767}}) {
    const std::string pair = "pair " + std::to_string(bad) + " ";
    b[bad].x = NAN;
    b4[bad].x = NAN;
    EXPECT_NE(message(false).find(pair), std::string::npos) << message(false);
    EXPECT_NE(message(true).find(pair), std::string::npos) << message(true);
    b[bad].x = 1.0f;
    b4[bad].x = 1.0f;
    a[bad].z = 3e30f;  // |a|^2 overflows float
    EXPECT_NE(message(false).find(pair), std::string::npos) << message(false);
    a[bad].z = 3.0f;
    w[bad] = -1.0f;
    EXPECT_NE(message(true).find("weight " + std::to_string(bad) + " "), std::string::npos) << message(true);
    w[bad] = 1.0f;
  }
  EXPECT_EQ(message(false), "no error");
}

TEST_P(AlignTest, UmeyamaMatchesEigenFarFromTheOrigin) {
  std::mt19937 rng(24);
  const std::size_t n = GetParam() == Backend::Cpu ? 100000 : 400000;
  for (bool withScaling : {false, true}) {
    const LMat3 r = randomRotation(rng);
    const long double scale = withScaling ? 1.7L : 1.0L;
    const glm::vec3 centre(4000.0f, -2500.0f, 300.0f), shift(-3000.0f, 1000.0f, 50.0f);
    std::normal_distribution<float> g;
    std::vector<glm::vec3> src(n), dst(n);
    for (std::size_t i = 0; i < n; ++i) {
      const glm::vec3 p(5.0f * g(rng), 3.0f * g(rng), 1.0f * g(rng));
      src[i] = centre + p;
      dst[i] = shift + apply(r, p, scale) + 0.001f * glm::vec3(g(rng), g(rng), g(rng));
    }
    long double rms = 0;
    const auto t = umeyamaOracle(&src[0].x, &dst[0].x, 3, n, withScaling, &rms);
    const RigidAlignment u = engine().umeyama(src, dst, withScaling);
    const long double c = t.topLeftCorner<3, 3>().determinant() > 0
                              ? std::cbrt(t.topLeftCorner<3, 3>().determinant())
                              : 0;
    const long double angle = matrixAngle(rowMajor(u.matrix), t.topLeftCorner<3, 3>() / c);
    long double terr = 0;
    for (int k = 0; k < 3; ++k) terr = std::max(terr, std::fabs(u.translation[k] - t(k, 3)));
    std::printf("umeyama %s n=%zu scale=%d: angle error %.3Lg rad, translation %.3Lg, scale %.3Lg, rms %.6g vs %.6Lg\n",
                toString(GetParam()), n, withScaling ? 1 : 0, angle, terr, std::fabs(u.scale - c),
                u.rms, rms);
    EXPECT_LE(angle, 2e-6L);
    EXPECT_LE(terr, 5e-3L);  // the points' float rounding at 4000 is 2.4e-4
    EXPECT_LE(std::fabs(u.scale - c), 1e-6L);
    // The residual comes from the sums: |rms^2 - exact| <= 6 eps 4 (varA + scale^2 varB) (alignment.hpp).
    const long double var = 5 * 5 + 3 * 3 + 1;
    EXPECT_LE(std::fabs(u.rms * u.rms - rms * rms), 6 * kEps * 4 * (1 + scale * scale) * var * 1.2L);
    EXPECT_FALSE(u.degenerate);
    const auto m4 = u.matrix4();
    EXPECT_NEAR(m4[3], u.translation.x, 0.0);
    EXPECT_NEAR(m4[15], 1.0, 0.0);
  }
  RigidAlignment u;
  std::vector<glm::vec3> s{{1, 2, 3}, {4, 5, 6}, {0, 1, 0}, {2, 0, 1}}, d = s;
  engine().umeyamaAsync(s, d, false, u).wait();
  EXPECT_LE(matrixAngle(rowMajor(u.matrix), LMat3::Identity()), 1e-6L);
  EXPECT_LE(glm::length(u.translation), 1e-5);
}

}  // namespace
}  // namespace vkrot::test
