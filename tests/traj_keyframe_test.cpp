// Keyframe slerp (Engine::slerpKeyframes, keyframe_slerp.comp) on every backend (Vulkan, CpuFast,
// Cpu) against the long-double oracle of the double keyframes (tests/support/trajectory_oracle.hpp)
// and against the float reference: >= 1 M seeded queries in any order, keyframe times exactly,
// far-from-zero time origins, near-antipodal and equal neighbours, the sizes where the call is
// batched or split, the clamp option and the errors. Bound (engine.hpp): sphere-angle error
// <= 8e-7 rad, | |q| - 1 | <= 4 eps; the measured maxima are printed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/checks.hpp"
#include "support/double_reference.hpp"
#include "support/engines.hpp"
#include "support/gpu_environment.hpp"
#include "support/random_data.hpp"
#include "support/random_track.hpp"
#include "support/trajectory_oracle.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot::test {
namespace {

constexpr double kKeyframeAngleBound = 8e-7;  // rad on the unit 3-sphere

class KeyframeSlerp : public BackendTest {
 protected:
  std::size_t batch() const { return GetParam() == Backend::Cpu ? std::size_t(1) << 16 : std::size_t(1) << 20; }
  std::string label(const std::string& what) const { return std::string(toString(GetParam())) + " " + what; }

  // Runs the queries on the backend and on the Cpu reference; checks both against the oracle.
  void check(const std::string& what, const Track& tr, const std::vector<float>& times, double origin,
             OutOfRange outside = OutOfRange::Error) {
    std::vector<glm::quat> out(times.size()), ref(times.size());
    const KeyframeOptions options{outside, origin};
    engine().slerpKeyframes(tr.times, tr.rotations, times, out, options);
    cpuEngine().slerpKeyframes(tr.times, tr.rotations, times, ref, options);
    ErrorStats angle, norm, vsCpu;
    std::size_t failures = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const glm::dquat exact = keyframeSlerpExact(tr.times, tr.rotations, (long double)origin + times[i]);
      const double a = rotationAngleBetween(toDouble(out[i]), exact);
      const double ac = rotationAngleBetween(toDouble(ref[i]), exact);
      const double n = std::abs(glm::length(toDouble(out[i])) - 1.0) / kEps;
      const double d = rotationAngleBetween(toDouble(out[i]), toDouble(ref[i]));
      angle.add(a, i);
      norm.add(n, i);
      vsCpu.add(d, i);
      if (!(a <= kKeyframeAngleBound && ac <= kKeyframeAngleBound && n <= kSlerpNormBoundEps &&
            d <= 2 * kKeyframeAngleBound) &&
          failures++ < 5) {
        ADD_FAILURE() << label(what) << " query " << i << " (t = " << times[i] << "): angle error " << a
                      << " rad, reference " << ac << " rad, norm error " << n << " eps, vs reference " << d;
      }
    }
    if (times.size() >= 1000) {
      std::printf("[ measured ] %s: %zu queries, sphere angle %s; | |q|-1 | max %.3g eps; vs Cpu max %.3g rad\n",
                  label(what).c_str(), times.size(), angle.summary("rad").c_str(), norm.max, vsCpu.max);
    }
    EXPECT_EQ(failures, 0u) << label(what);
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, KeyframeSlerp, ::testing::Values(Backend::Vulkan, Backend::CpuFast, Backend::Cpu),
                         backendName);

TEST_P(KeyframeSlerp, RandomQueriesInAnyOrder) {
  RandomData rng(11);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 3.0);
  std::vector<float> times(batch());
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()));
  check("32 keys, random order", tr, times, 0.0);
  std::sort(times.begin(), times.end());
  check("32 keys, sorted", tr, times, 0.0);
}

TEST_P(KeyframeSlerp, ManyKeysAndLargeSteps) {
  RandomData rng(12);
  const Track tr = randomTrack(rng, 1000, -50.0, 1e-3, 0.2, 3.1);  // steps up to nearly pi
  std::vector<float> times(batch() / 4);
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()));
  check("1000 keys", tr, times, 0.0);
}

TEST_P(KeyframeSlerp, AtKeyframeTimesAndEnds) {
  RandomData rng(13);
  const Track tr = randomTrack(rng, 40, 2.0, 0.01, 3.0, 2.0);
  std::vector<float> times;
  for (double t : tr.times) {
    times.push_back(static_cast<float>(t));
    times.push_back(std::nextafter(static_cast<float>(t), 1e9f));
    times.push_back(std::nextafter(static_cast<float>(t), -1e9f));
  }
  times.erase(std::remove_if(times.begin(), times.end(),
                             [&](float t) { return t < float(tr.times.front()) || t > float(tr.times.back()); }),
              times.end());
  check("keyframe times", tr, times, 0.0);
  // Keyframe times that float holds exactly: the keyframe's own rotation.
  Track ex = tr;
  for (std::size_t i = 0; i < ex.times.size(); ++i) ex.times[i] = 2.0 + 0.25 * double(i);
  std::vector<glm::quat> out(ex.times.size());
  std::vector<float> exact(ex.times.begin(), ex.times.end());
  engine().slerpKeyframes(ex.times, ex.rotations, exact, out);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_LE(rotationAngleBetween(toDouble(out[i]), ex.rotations[i]), kKeyframeAngleBound) << "keyframe " << i;
  }
}

TEST_P(KeyframeSlerp, FarFromZeroTimeOrigin) {
  RandomData rng(14);
  const double origin = 1.7e9;  // Unix seconds: float cannot hold them, offsets it can
  const Track tr = randomTrack(rng, 20, origin + 0.25, 0.005, 0.1, 1.0);
  std::vector<float> times(batch() / 4);
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()) - origin);
  check("origin 1.7e9 s", tr, times, origin);
}

TEST_P(KeyframeSlerp, EqualAndNearAntipodalNeighbours) {
  const glm::dquat a = ref::quatFromXyzw<double>(0.1, -0.2, 0.3, 0.9);
  const glm::dquat b = ref::fromAxisAngle<double>(glm::dvec3(0, 0, 1), 3.14159) * a;  // nearly opposite
  const Track tr{{0.0, 1.0, 2.0, 3.0}, {a, a, -a, b}};
  std::vector<float> times;
  for (int i = 0; i <= 3000; ++i) times.push_back(float(i) / 1000.0f);
  check("equal and near-antipodal", tr, times, 0.0);
}

TEST_P(KeyframeSlerp, SizesBatchedAndSplit) {
  RandomData rng(15);
  const Track tr = randomTrack(rng, 7, 0.0, 0.1, 1.0, 2.0);
  for (std::size_t n : {0u, 1u, 3u, 63u, 127u, 128u, 2047u, 65535u, 65536u, 65537u, 200003u}) {
    if (GetParam() == Backend::Cpu && n > 70000) continue;
    std::vector<float> times(n);
    for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()));
    check("n = " + std::to_string(n), tr, times, 0.0);
  }
}

TEST_P(KeyframeSlerp, ClampAndOutOfRange) {
  const Track tr{{1.0, 2.0, 4.0},
                 {ref::quatFromXyzw<double>(0, 0, 0, 1), ref::fromAxisAngle<double>(glm::dvec3(1, 0, 0), 1.0),
                  ref::fromAxisAngle<double>(glm::dvec3(0, 1, 0), 2.0)}};
  const std::vector<float> times{1.5f, 0.5f, 5.0f, 4.0f};
  std::vector<glm::quat> out(times.size());
  try {
    engine().slerpKeyframes(tr.times, tr.rotations, times, out);
    ADD_FAILURE() << "a time before the first keyframe was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("query time 1 (0.5)"), std::string::npos) << e.what();
  }
  Future f = engine().slerpKeyframesAsync(tr.times, tr.rotations, times, out);
  EXPECT_THROW(f.wait(), Error);
  engine().slerpKeyframes(tr.times, tr.rotations, times, out, {OutOfRange::Clamp, 0.0});
  EXPECT_LE(rotationAngleBetween(toDouble(out[1]), tr.rotations[0]), kKeyframeAngleBound);
  EXPECT_LE(rotationAngleBetween(toDouble(out[2]), tr.rotations[2]), kKeyframeAngleBound);
  EXPECT_LE(rotationAngleBetween(toDouble(out[3]), tr.rotations[2]), kKeyframeAngleBound);
  check("clamped", tr, times, 0.0, OutOfRange::Clamp);
}

TEST_P(KeyframeSlerp, AsyncTwinGivesTheSameBits) {
  RandomData rng(16);
  const Track tr = randomTrack(rng, 32, 0.0, 0.05, 1.0, 3.0);
  std::vector<float> times(100003);
  for (float& t : times) t = static_cast<float>(rng.uniform(tr.times.front(), tr.times.back()));
  std::vector<glm::quat> a(times.size()), b(times.size());
  engine().slerpKeyframes(tr.times, tr.rotations, times, a);
  engine().slerpKeyframesAsync(tr.times, tr.rotations, times, b).wait();
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(glm::quat)));
}

TEST_P(KeyframeSlerp, RejectsBadArguments) {
  const glm::dquat id = ref::quatFromXyzw<double>(0, 0, 0, 1);
  std::vector<float> times{0.5f};
  std::vector<glm::quat> out(1);
  auto rejects = [&](std::vector<double> kt, std::vector<glm::dquat> kq, std::vector<float> t, std::size_t outSize,
                     const std::string& words) {
    std::vector<glm::quat> o(outSize);
    try {
      engine().slerpKeyframes(kt, kq, t, o);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::InvalidArgument);
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  rejects({0.0}, {id}, times, 1, "at least 2 keyframes");
  rejects({0.0, 1.0}, {id}, times, 1, "keyframe rotations");
  rejects({0.0, 0.0}, {id, id}, times, 1, "strictly increasing");
  rejects({0.0, 1.0}, {id, glm::dquat(0, 0, 0, 0)}, times, 1, "keyframe 1's rotation");
  rejects({0.0, 1.0}, {id, id}, {std::numeric_limits<float>::quiet_NaN()}, 1, "query time 0 is NaN");
  rejects({0.0, 1.0}, {id, id}, times, 2, "the output has 2");
  rejects({0.0, std::nextafter(0.0, 1.0)}, {id, id}, {0.0f}, 1, "same float time");
}

}  // namespace
}  // namespace vkrot::test
