// The CPU fast path's reduction partials (src/cpufast/reduce_kernels.cpp) on every SIMD target
// this CPU runs, entry by entry against the same float terms summed in double
// (ref::meanSumsDouble / ref::pairsSumsDouble over each block), with the accumulation bound of
// cpufast/reduce.hpp: |partial - exact| <= (2 eps + 2^-36) sum |term| per entry, eps = 2^-24.
// The inputs have a large dynamic range, and one case is ordered against float accumulation
// (in each 64 records, 16 large terms first, then 48 that are each half an ulp of a large one):
// the kernel's pairwise runs of 4 vectors lose one small term of three there (0.5 of the bound on
// AVX-512); the same runs summed one after another in float (tried), or a block summed in float,
// lose every one: 1.5x the bound.
// Also: the engine's results are the same bits for 1, 2 and 3 threads (engine.hpp).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include "cpufast/cpufast.hpp"
#include "cpufast/reduce.hpp"
#include "support/engines.hpp"
#include "support/simd_targets.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_reduce.hpp"

namespace vkrot::test {
namespace {

constexpr double kEps = 0x1p-24;
constexpr std::size_t kBlock = 16384;  // CpuFast's records per block (engine/reduce.cpp)

double accumulationBound(double magnitude) { return (2.0 * kEps + 0x1p-36) * magnitude; }

class ReduceFastIsa : public ::testing::TestWithParam<std::int64_t> {
 protected:
  void SetUp() override {
    hwy::SetSupportedTargetsForTest(GetParam());
    ASSERT_STREQ(cpufast::targetName(), hwy::TargetName(GetParam()));
  }
  void TearDown() override { hwy::SetSupportedTargetsForTest(0); }
  cpufast::ThreadPool pool_{2};
};

INSTANTIATE_TEST_SUITE_P(Targets, ReduceFastIsa, ::testing::ValuesIn(runnableTargets()), targetTestName);

// Weights 2^k, k uniform in [-40, 40]; with adversarial = true, in each 64 records 2^24 for
// the first 16 and 1 (half an ulp of 2^24: lost when added to it in float) for the other 48.
std::vector<float> weights(std::mt19937& rng, std::size_t n, bool adversarial) {
  std::vector<float> w(n);
  std::uniform_int_distribution<int> k(-40, 40);
  for (std::size_t i = 0; i < n; ++i) w[i] = adversarial ? (i % 64 < 16 ? 0x1p24f : 1.0f) : std::ldexp(1.0f, k(rng));
  return w;
}

struct Worst {
  double ratio = 0.0;  // max |partial - exact| / bound
  std::size_t over = 0;
  std::string first;  // the first entry over the bound
  void check(double got, double exact, double magnitude, const std::string& what) {
    const double err = std::fabs(got - exact);
    const double bound = accumulationBound(magnitude);
    if (bound > 0.0) ratio = std::max(ratio, err / bound);
    if (err <= bound) return;
    if (over++ == 0) first = what + ": " + std::to_string(got) + " against " + std::to_string(exact);
  }
  ~Worst() { EXPECT_EQ(over, 0u) << "entries over the bound, the first: " << first; }
};

void checkMean(cpufast::ThreadPool& pool, const std::vector<float>& q, const std::vector<float>* w,
               const char* label) {
  const std::size_t n = q.size() / 4, blocks = n / kBlock;
  std::vector<double> partials(blocks * ref::kMeanSums);
  cpufast::meanPartials(pool, q.data(), w ? w->data() : nullptr, blocks, kBlock, partials.data());
  std::vector<float> absQ(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) absQ[i] = std::fabs(q[i]);
  Worst worst;
  for (std::size_t b = 0; b < blocks; ++b) {
    std::array<double, ref::kMeanSums> exact{}, magnitude{};
    const float* wb = w ? w->data() + b * kBlock : nullptr;
    ref::meanSumsDouble(q.data() + 4 * b * kBlock, wb, kBlock, exact.data());
    // The terms of |q| are the magnitudes of q's terms, bit for bit (f >= 0).
    ref::meanSumsDouble(absQ.data() + 4 * b * kBlock, wb, kBlock, magnitude.data());
    for (std::size_t j = 0; j < ref::kMeanSums; ++j) {
      worst.check(partials[b * ref::kMeanSums + j], exact[j], magnitude[j],
                  std::string(label) + " block " + std::to_string(b) + " entry " + std::to_string(j));
    }
  }
  std::printf("[ %-6s ] mean %s: worst error %.3f of the bound\n", hwy::TargetName(hwy::SupportedTargets()),
              label, worst.ratio);
}

void checkPairs(cpufast::ThreadPool& pool, const std::vector<float>& a, const std::vector<float>& b,
                unsigned stride, const std::vector<float>* w, const char* label) {
  const std::size_t n = a.size() / stride, blocks = n / kBlock;
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  std::vector<double> partials(blocks * ref::kPairSums);
  cpufast::pairPartials(pool, a.data(), b.data(), stride, w ? w->data() : nullptr, blocks, kBlock, zero, zero,
                        partials.data());
  std::vector<float> absA(a.size()), absB(b.size());
  for (std::size_t i = 0; i < a.size(); ++i) absA[i] = std::fabs(a[i]), absB[i] = std::fabs(b[i]);
  Worst worst;
  for (std::size_t k = 0; k < blocks; ++k) {
    std::array<double, ref::kPairSums> exact{}, magnitude{};
    const std::size_t first = k * kBlock;
    const float* wk = w ? w->data() + first : nullptr;
    ref::pairsSumsDouble(a.data() + stride * first, b.data() + stride * first, stride, wk, kBlock, zero, zero,
                         exact.data());
    ref::pairsSumsDouble(absA.data() + stride * first, absB.data() + stride * first, stride, wk, kBlock, zero,
                         zero, magnitude.data());
    for (std::size_t j = 0; j < ref::kPairSums; ++j) {
      worst.check(partials[k * ref::kPairSums + j], exact[j], magnitude[j],
                  std::string(label) + " block " + std::to_string(k) + " entry " + std::to_string(j));
    }
  }
  std::printf("[ %-6s ] pairs %s (stride %u): worst error %.3f of the bound\n",
              hwy::TargetName(hwy::SupportedTargets()), label, stride, worst.ratio);
}

TEST_P(ReduceFastIsa, MeanPartialsWithinTheAccumulationBound) {
  std::mt19937 rng(31);
  const std::size_t n = 48 * kBlock;  // 786 K records
  std::normal_distribution<float> g;
  std::uniform_int_distribution<int> scale(-20, 20);
  std::vector<float> q(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const float s = std::ldexp(1.0f, scale(rng));  // |q| need not be 1
    for (int c = 0; c < 4; ++c) q[4 * i + c] = s * g(rng);
  }
  checkMean(pool_, q, nullptr, "unweighted");
  const std::vector<float> w = weights(rng, n, false);
  checkMean(pool_, q, &w, "weights 2^-40..2^40");
  const std::vector<float> adversarial = weights(rng, n, true);
  checkMean(pool_, q, &adversarial, "adversarial order");
}

TEST_P(ReduceFastIsa, PairPartialsWithinTheAccumulationBound) {
  std::mt19937 rng(32);
  const std::size_t n = 32 * kBlock;  // 524 K pairs
  std::normal_distribution<float> g;
  std::uniform_int_distribution<int> scale(-15, 15);
  const std::vector<float> w = weights(rng, n, false);
  const std::vector<float> adversarial = weights(rng, n, true);
  for (unsigned stride : {3u, 4u}) {
    std::vector<float> a(stride * n), b(stride * n);
    for (std::size_t i = 0; i < n; ++i) {
      const float sa = std::ldexp(1.0f, scale(rng)), sb = std::ldexp(1.0f, scale(rng));
      for (unsigned c = 0; c < stride; ++c) a[stride * i + c] = sa * g(rng), b[stride * i + c] = sb * g(rng);
    }
    checkPairs(pool_, a, b, stride, nullptr, "unweighted");
    checkPairs(pool_, a, b, stride, &w, "weights 2^-40..2^40");
    // Unit vectors: the terms' magnitudes are the weights' (the ordering is what counts).
    for (std::size_t i = 0; i < n; ++i) {
      for (unsigned c = 0; c < 3; ++c) a[stride * i + c] = b[stride * i + c] = c == i % 3 ? 1.0f : 0.0f;
    }
    checkPairs(pool_, a, b, stride, &adversarial, "adversarial order");
  }
}

// The weight sum is an accumulated entry with exact terms: MeanRotation::weightSum shows the
// whole chain (partials, then the host's double sums) on the engine.
TEST(ReduceFast, AdversarialWeightSumWithinTheBound) {
  const std::size_t n = 4 * 1024 * 1024 + 777;  // 4 M records and a tail
  std::mt19937 rng(33);
  const std::vector<float> w = weights(rng, n, true);
  std::vector<glm::quat> q(n, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  long double exact = 0;
  for (float v : w) exact += v;
  const MeanRotation m = cpuFastEngine().meanRotation(q, w);
  const double err = std::fabs(m.weightSum - static_cast<double>(exact));
  std::printf("[ CpuFast ] adversarial weight sum: error %.6g, %.3f of the bound\n", err,
              err / accumulationBound(static_cast<double>(exact)));
  EXPECT_LE(err, accumulationBound(static_cast<double>(exact)) + 0x1p-40 * static_cast<double>(exact));
}

// engine.hpp: results are the same bits for any thread count (the blocks are fixed, each one a
// task, and the host adds their partials in order).
TEST(ReduceFast, SameBitsForEveryThreadCount) {
  const std::size_t n = 40 * kBlock + 1234;
  std::mt19937 rng(34);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> uw(0.0f, 5.0f);
  std::vector<glm::quat> q(n);
  std::vector<glm::vec3> a(n), b(n);
  std::vector<float> w(n);
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = glm::quat(g(rng), g(rng), g(rng), g(rng));
    a[i] = glm::vec3(g(rng), g(rng), g(rng)) + 100.0f;
    b[i] = glm::vec3(g(rng), g(rng), g(rng)) - 50.0f;
    w[i] = uw(rng);
  }
  Engine one = makeEngine(Backend::CpuFast, 1);
  const MeanRotation m1 = one.meanRotation(q, w);
  const VectorAlignment v1 = one.alignVectors(a, b, w);
  const RigidAlignment u1 = one.umeyama(b, a, true);
  for (unsigned threads : {2u, 3u}) {
    Engine e = makeEngine(Backend::CpuFast, threads);
    const MeanRotation m = e.meanRotation(q, w);
    const VectorAlignment v = e.alignVectors(a, b, w);
    const RigidAlignment u = e.umeyama(b, a, true);
    EXPECT_EQ(std::memcmp(&m.rotation, &m1.rotation, sizeof m.rotation), 0) << threads;
    EXPECT_EQ(std::memcmp(m.eigenvalues.data(), m1.eigenvalues.data(), sizeof m.eigenvalues), 0) << threads;
    EXPECT_EQ(m.weightSum, m1.weightSum) << threads;
    EXPECT_EQ(std::memcmp(v.matrix.data(), v1.matrix.data(), sizeof v.matrix), 0) << threads;
    EXPECT_EQ(v.rssd, v1.rssd) << threads;
    EXPECT_EQ(std::memcmp(u.matrix.data(), u1.matrix.data(), sizeof u.matrix), 0) << threads;
    EXPECT_EQ(std::memcmp(&u.translation, &u1.translation, sizeof u.translation), 0) << threads;
    EXPECT_EQ(u.scale, u1.scale) << threads;
  }
}

}  // namespace
}  // namespace vkrot::test
