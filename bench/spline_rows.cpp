// vkrot_bench --spline (spline_rows.hpp).
#include "spline_rows.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <thread>

#include <glm/gtc/quaternion.hpp>

#include "best_of.hpp"
#include "harness.hpp"
#include "vkrot/engine.hpp"
#include "vkrot/reference_spline.hpp"

namespace bench {
namespace {

// The scalar reference per query on `threads` threads, one pass per output as the engine runs
// them (each pass evaluates the whole sample, as the CPU fast path's loop did).
void scalarLoop(const vkrot::ref::KeyframeTable& table, const std::vector<float>& t, glm::quat* q, glm::vec3* w,
                glm::vec3* a, unsigned threads) {
  const std::size_t n = t.size();
  const auto pass = [&](int what) {
    std::vector<std::thread> pool;
    for (unsigned k = 0; k < threads; ++k) {
      pool.emplace_back([&, k] {
        for (std::size_t i = n * k / threads, e = n * (k + 1) / threads; i < e; ++i) {
          const vkrot::ref::SplineSample s = vkrot::ref::rotationSpline(table.data.data(), table.keyCount, t[i]);
          if (what == 0) q[i] = s.rotation;
          if (what == 1) w[i] = s.angularVelocity;
          if (what == 2) a[i] = s.angularAcceleration;
        }
      });
    }
    for (auto& th : pool) th.join();
  };
  if (q) pass(0);
  if (w) pass(1);
  if (a) pass(2);
}

}  // namespace

int runSplineRows(const std::vector<std::string>& args) {
  const bool quick = std::find(args.begin(), args.end(), "--quick") != args.end();
  const std::size_t n = sizeArgument(args, quick ? std::size_t(1) << 16 : std::size_t(32) << 20);
  const int reps = quick ? 1 : 3;
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());

  vkrot::EngineOptions o;
  o.backend = vkrot::Backend::CpuFast;
  vkrot::Engine fast(o);

  constexpr std::size_t kKeys = 32;
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> step(0.0, 2.0), gap(0.05, 1.0);
  std::vector<double> keyTimes(kKeys);
  std::vector<glm::dquat> keys(kKeys);
  glm::dquat q = glm::normalize(glm::dquat(g(rng), g(rng), g(rng), g(rng)));
  double time = 0.0;
  for (std::size_t k = 0; k < kKeys; ++k) {
    keyTimes[k] = time;
    keys[k] = q;
    time += gap(rng);
    const glm::dvec3 axis = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    q = glm::normalize(glm::angleAxis(step(rng), axis) * q);
  }
  std::uniform_real_distribution<float> ut(0.0f, float(keyTimes.back()));
  std::vector<float> t(n);
  for (float& v : t) v = ut(rng);
  std::vector<glm::quat> rot(n), rotRef(n);
  std::vector<glm::vec3> vel(n), acc(n), velRef(n), accRef(n);
  const vkrot::ref::RotationSplineSolution solution = vkrot::ref::solveRotationSpline(keyTimes, keys);
  const vkrot::ref::KeyframeTable table = vkrot::ref::makeSplineTable(keyTimes, solution, 0.0, false);

  std::printf("rotation spline, K = %zu keyframes, N = %zu random query times, best of %d\n", kKeys, n, reps);
  std::printf("%-14s %-62s %9s %9s\n", "outputs", "path", "ms", "Mquery/s");
  const auto print = [&](const char* outputs, const std::string& path, double s) {
    std::printf("%-14s %-62.62s %9.2f %9.1f\n", outputs, path.c_str(), s * 1e3, double(n) / s / 1e6);
    std::fflush(stdout);
  };
  const std::string fastName = std::string("vkrot cpu-fast (") + fast.describe() + ")";
  print("rotation", fastName, best(reps, [&] { fast.rotationSpline(keyTimes, keys, t, {rot, {}, {}}); }));
  print("rotation", "scalar reference loop, " + std::to_string(threads) + " threads",
        best(reps, [&] { scalarLoop(table, t, rotRef.data(), nullptr, nullptr, threads); }));
  print("rot+vel+acc", fastName, best(reps, [&] { fast.rotationSpline(keyTimes, keys, t, {rot, vel, acc}); }));
  print("rot+vel+acc", "scalar reference loop, " + std::to_string(threads) + " threads",
        best(reps, [&] { scalarLoop(table, t, rotRef.data(), velRef.data(), accRef.data(), threads); }));
  print("rot+vel+acc", "scalar reference loop, 1 thread",
        best(1, [&] { scalarLoop(table, t, rotRef.data(), velRef.data(), accRef.data(), 1); }));

  // The host's solve (double, O(K) per fixed-point sweep), which every call made before
  // KeyframeOptions::solvedSpline let a caller (the point-cloud job) solve once for many calls.
  for (const std::size_t k : {kKeys, std::size_t(6000)}) {
    std::vector<double> kt(k);
    std::vector<glm::dquat> kq(k);
    glm::dquat r = keys[0];
    for (std::size_t i = 0; i < k; ++i) {
      kt[i] = 0.01 * double(i);
      kq[i] = r;
      r = glm::normalize(glm::angleAxis(0.02 * step(rng), glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)))) * r);
    }
    int sweeps = 0;
    const double s = best(reps, [&] { sweeps = vkrot::ref::solveRotationSpline(kt, kq).iterations; });
    std::printf("%-14s %-62s %9.3f   (%d sweeps)\n", "host solve", ("ref::solveRotationSpline, K = " + std::to_string(k) +
                ", 100 Hz poses").c_str(), s * 1e3, sweeps);
  }

  // The results against the reference's: the spline's bounds (engine.hpp), loosely (2x) scaled
  // by the largest output magnitude seen, so that a wrong kernel fails the run.
  double wScale = 0, aScale = 0;
  for (std::size_t i = 0; i < n; ++i) {
    wScale = std::max(wScale, double(glm::length(velRef[i])));
    aScale = std::max(aScale, double(glm::length(accRef[i])));
  }
  std::size_t bad = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // The sphere angle between them, 2 atan2(|a - b|, |a + b|) on the same hemisphere.
    const glm::dquat x(rot[i]), y0(rotRef[i]);
    const glm::dquat y = glm::dot(x, y0) < 0 ? -y0 : y0;
    const bool ok = 2.0 * std::atan2(glm::length(x - y), glm::length(x + y)) <= 8e-6 && glm::length(vel[i] - velRef[i]) <= 8e-6 * wScale &&
                    glm::length(acc[i] - accRef[i]) <= 8e-6 * (aScale + wScale * wScale);
    if (!ok && bad++ < 3) std::printf("MISMATCH: query %zu (t = %g) differs from the reference\n", i, double(t[i]));
  }
  return bad == 0 ? 0 : 1;
}

}  // namespace bench
