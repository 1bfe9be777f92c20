// vk_probe: the Vulkan layer's own probe. Times, in one run and on one device, the plain
// one-point-per-invocation kernels against the device-tuned variants (rotate by one quaternion,
// both layouts, 8 M and 32 M points, and the other rotate kernels at 8 M), the memory paths
// (imported in place, mapped copies, staged), an empty submit + fence wait and a 64-point call,
// and prints ratios. Medians of several repetitions, plain and tuned interleaved so that a busy
// machine slows both alike: compare ratios, not absolute numbers, across runs.
//
//   vk_probe [--reps N] [--quick]     (--quick: 1 M points, for a smoke run)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/engine_access.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "vkrot/engine.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Runs each of `runs` `reps` times, interleaved; returns their medians (and, in `minima`, their
// fastest runs: on a busy machine the better estimate of what a short call itself costs).
std::vector<double> timeInterleaved(const std::vector<std::function<void()>>& runs, int reps,
                                    std::vector<double>* minima = nullptr) {
  std::vector<std::vector<double>> times(runs.size());
  for (const auto& run : runs) run();  // warm-up: pipelines, buffers, first-touch page faults
  for (int r = 0; r < reps; ++r) {
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const auto t0 = Clock::now();
      runs[k]();
      times[k].push_back(seconds(t0, Clock::now()));
    }
  }
  std::vector<double> medians;
  for (auto& t : times) medians.push_back(median(t));
  if (minima) {
    minima->clear();
    for (auto& t : times) minima->push_back(*std::min_element(t.begin(), t.end()));
  }
  return medians;
}

const vkrot::gpu::CallInfo& lastCall(vkrot::Engine& e) {
  return vkrot::EngineAccess::runtime(e)->lastCall();
}

std::string describeCall(vkrot::Engine& e) {
  const auto& c = lastCall(e);
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s, %s, %u in place, %u chunk(s), %u dispatch(es), %u set write(s)",
                c.variant, c.staged ? "staged" : "direct", c.importedArrays, c.chunks, c.dispatches,
                c.descriptorWrites);
  return buf;
}

template <class P>
std::vector<P> randomPoints(std::size_t n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-100.0f, 100.0f);
  std::vector<P> points(n);
  for (auto& p : points) {
    for (int k = 0; k < P::length(); ++k) p[k] = u(rng);
  }
  return points;
}

// The largest |tuned - plain| over all coordinates, in units of FLT_EPSILON * |p|.
template <class P>
double maxDifference(const std::vector<P>& in, const std::vector<P>& a, const std::vector<P>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < in.size(); i += 101) {
    const double scale = std::sqrt(double(in[i].x) * in[i].x + double(in[i].y) * in[i].y +
                                   double(in[i].z) * in[i].z) * 1.1920929e-7;
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(double(a[i][k]) - b[i][k]) / scale);
  }
  return worst;
}

struct Engines {
  vkrot::Engine tuned, plain;
};

vkrot::EngineOptions options(bool plain, bool staging = false, bool import = true) {
  vkrot::EngineOptions o;
  o.forcePlainKernels = plain;
  o.forceStaging = staging;
  o.hostImport = import;
  return o;
}

template <class P>
void rotateUniform(Engines& e, std::size_t n, int reps, std::mt19937& rng, const char* layout) {
  const auto in = randomPoints<P>(n, rng);
  std::vector<P> outTuned(n), outPlain(n);
  const glm::quat q = vkrot::ref::quatFromWxyz(0.73029674f, 0.18257418f, 0.36514837f, 0.54772256f);
  const auto t = timeInterleaved(
      {[&] { e.plain.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(outPlain)); },
       [&] { e.tuned.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(outTuned)); }},
      reps);
  std::printf("rotate_quat %-10s N=%3zu M  plain %8.2f ms %7.1f Mpts/s | tuned %8.2f ms %7.1f Mpts/s"
              " | tuned/plain speed %5.2fx | max |tuned-plain| %.2g eps|p|\n",
              layout, n >> 20, t[0] * 1e3, n / t[0] / 1e6, t[1] * 1e3, n / t[1] / 1e6, t[0] / t[1],
              maxDifference(in, outTuned, outPlain));
  std::printf("    plain: %s\n    tuned: %s\n", describeCall(e.plain).c_str(), describeCall(e.tuned).c_str());
}

void otherKernels(Engines& e, std::size_t n, int reps, std::mt19937& rng) {
  using glm::vec3;
  using glm::vec4;
  const auto in3 = randomPoints<vec3>(n, rng);
  const auto in4 = randomPoints<vec4>(n, rng);
  std::vector<vec3> out3(n);
  std::vector<vec4> out4(n);
  std::vector<glm::quat> qs(n);
  std::vector<vec4> aa(n);
  std::normal_distribution<float> g;
  for (std::size_t i = 0; i < n; ++i) {
    qs[i] = vkrot::ref::quatFromXyzw(g(rng), g(rng), g(rng), g(rng));
    aa[i] = vec4(g(rng), g(rng), g(rng), g(rng));
  }
  struct Case {
    const char* name;
    std::function<void(vkrot::Engine&)> run;
  };
  const std::vector<Case> cases{
      {"rotate_quat_each packed", [&](vkrot::Engine& x) { x.rotate(qs, vkrot::ConstPointSpan(in3), vkrot::PointSpan(out3)); }},
      {"rotate_quat_each xyzw", [&](vkrot::Engine& x) { x.rotate(qs, vkrot::ConstPointSpan(in4), vkrot::PointSpan(out4)); }},
      {"rotate_axis_angle packed", [&](vkrot::Engine& x) { x.rotateAxisAngle({1, 2, 3}, 0.7, vkrot::ConstPointSpan(in3), vkrot::PointSpan(out3)); }},
      {"rotate_axis_angle xyzw", [&](vkrot::Engine& x) { x.rotateAxisAngle({1, 2, 3}, 0.7, vkrot::ConstPointSpan(in4), vkrot::PointSpan(out4)); }},
      {"rotate_axis_angle_each packed", [&](vkrot::Engine& x) { x.rotateAxisAngle(aa, vkrot::ConstPointSpan(in3), vkrot::PointSpan(out3)); }},
      {"rotate_axis_angle_each xyzw", [&](vkrot::Engine& x) { x.rotateAxisAngle(aa, vkrot::ConstPointSpan(in4), vkrot::PointSpan(out4)); }},
  };
  for (const auto& c : cases) {
    const auto t = timeInterleaved({[&] { c.run(e.plain); }, [&] { c.run(e.tuned); }}, reps);
    std::printf("%-30s N=%3zu M  plain %8.2f ms %7.1f Mpts/s | tuned %8.2f ms %7.1f Mpts/s | tuned/plain speed %5.2fx\n",
                c.name, n >> 20, t[0] * 1e3, n / t[0] / 1e6, t[1] * 1e3, n / t[1] / 1e6, t[0] / t[1]);
  }
}

// The memory paths for one kernel (tuned rotate_quat, xyzw): in place (imported) vs copies
// through mapped buffers vs unaligned input (not importable) vs the staged path.
void memoryPaths(std::size_t n, int reps, std::mt19937& rng) {
  vkrot::Engine direct(options(false)), mapped(options(false, false, false)),
      staged(options(false, true, true)), stagedMapped(options(false, true, false));
  const auto in = randomPoints<glm::vec4>(n, rng);
  std::vector<glm::vec4> out(n);
  // The same points 4 bytes past a 16-byte boundary: no descriptor offset can start there.
  std::vector<float> shifted(n * 4 + 4);
  std::memcpy(shifted.data() + 1, in.data(), n * sizeof(glm::vec4));
  std::vector<float> shiftedOut(n * 4 + 4);
  const std::span<const glm::vec4> unaligned(reinterpret_cast<const glm::vec4*>(shifted.data() + 1), n);
  const std::span<glm::vec4> unalignedOut(reinterpret_cast<glm::vec4*>(shiftedOut.data() + 1), n);
  const glm::quat q = vkrot::ref::quatFromWxyz(0.5f, 0.5f, 0.5f, 0.5f);
  std::vector<std::string> what(5);
  const auto t = timeInterleaved(
      {[&] { direct.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); what[0] = describeCall(direct); },
       [&] { mapped.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); what[1] = describeCall(mapped); },
       [&] { direct.rotate(q, vkrot::ConstPointSpan(unaligned), vkrot::PointSpan(unalignedOut)); what[2] = describeCall(direct); },
       [&] { staged.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); what[3] = describeCall(staged); },
       [&] { stagedMapped.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); what[4] = describeCall(stagedMapped); }},
      reps);
  const char* names[] = {"imported (16-byte aligned)", "mapped copies (hostImport off)",
                         "unaligned input (mapped)", "staged, imported source", "staged, mapped source"};
  for (int k = 0; k < 5; ++k) {
    std::printf("  %-32s %8.2f ms %7.1f Mpts/s  x%.2f vs imported   [%s]\n", names[k], t[k] * 1e3,
                n / t[k] / 1e6, t[0] / t[k], what[k].c_str());
  }
}

// Where the tuned kernels start to pay: plain vs tuned on small calls (each call is one submit;
// a tuned call whose size is not a whole number of blocks adds a plain dispatch for the rest).
void crossover(Engines& e, int reps, std::mt19937& rng) {
  for (std::size_t n : {256u, 1024u, 4096u, 16384u, 65536u}) {
    for (std::size_t extra : {0u, 3u}) {
      const auto in = randomPoints<glm::vec3>(n + extra, rng);
      std::vector<glm::vec3> out(n + extra);
      const glm::quat q = vkrot::ref::quatFromWxyz(0.5f, 0.5f, 0.5f, 0.5f);
      const auto t = timeInterleaved(
          {[&] { e.plain.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); },
           [&] { e.tuned.rotate(q, vkrot::ConstPointSpan(in), vkrot::PointSpan(out)); }},
          reps);
      std::printf("  packed N=%6zu  plain %7.1f us  tuned %7.1f us  tuned/plain speed %5.2fx  [%s]\n",
                  n + extra, t[0] * 1e6, t[1] * 1e6, t[0] / t[1], describeCall(e.tuned).c_str());
    }
  }
}

void smallCalls(Engines& e, int reps) {
  vkrot::gpu::Context context({});
  vkrot::gpu::Commands commands(context);
  std::vector<glm::vec4> p4(64, glm::vec4(1, 2, 3, 4));
  std::vector<glm::vec3> p3(64, glm::vec3(1, 2, 3));
  const glm::quat q = vkrot::ref::quatFromWxyz(0.5f, 0.5f, 0.5f, 0.5f);
  std::vector<double> m;
  const auto t = timeInterleaved(
      {[&] { commands.submitEmptyAndWait(); }, [&] { e.tuned.rotate(q, p4); },
       [&] { e.plain.rotate(q, p4); }, [&] { e.tuned.rotate(q, p3); }},
      reps, &m);
  std::printf("                                   median            fastest\n");
  std::printf("empty submit + fence wait          %7.1f us          %7.1f us\n", t[0] * 1e6, m[0] * 1e6);
  std::printf("64-point rotate, xyzw, tuned       %7.1f us = %.2fx  %7.1f us = %.2fx the empty submit  [%s]\n",
              t[1] * 1e6, t[1] / t[0], m[1] * 1e6, m[1] / m[0], describeCall(e.tuned).c_str());
  std::printf("64-point rotate, xyzw, plain       %7.1f us = %.2fx  %7.1f us = %.2fx\n", t[2] * 1e6,
              t[2] / t[0], m[2] * 1e6, m[2] / m[0]);
  e.tuned.rotate(q, p3);
  std::printf("64-point rotate, packed, tuned     %7.1f us = %.2fx  %7.1f us = %.2fx  [%s]\n", t[3] * 1e6,
              t[3] / t[0], m[3] * 1e6, m[3] / m[0], describeCall(e.tuned).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 5;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--reps") == 0 && i + 1 < argc) reps = std::atoi(argv[++i]);
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
  }
  try {
    Engines e{vkrot::Engine(options(false)), vkrot::Engine(options(true))};
    std::printf("device: %s\n", e.tuned.describe().c_str());
    std::printf("medians of %d repetitions, plain and tuned interleaved (LP_NUM_THREADS=%s)\n\n", reps,
                std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "default");
    std::mt19937 rng(7);
    const std::size_t sizes[] = {quick ? std::size_t(1) << 20 : std::size_t(8) << 20, std::size_t(32) << 20};
    for (std::size_t n : sizes) {
      if (quick && n > (std::size_t(1) << 20)) break;
      rotateUniform<glm::vec3>(e, n, reps, rng, "packed xyz");
      rotateUniform<glm::vec4>(e, n, reps, rng, "xyzw");
    }
    std::printf("\n");
    otherKernels(e, quick ? std::size_t(1) << 20 : std::size_t(8) << 20, reps, rng);
    std::printf("\nmemory paths, tuned rotate_quat xyzw, N = %u M:\n", (quick ? 1u : 8u));
    memoryPaths(quick ? std::size_t(1) << 20 : std::size_t(8) << 20, reps, rng);
    std::printf("\nsmall calls, plain vs tuned:\n");
    crossover(e, quick ? 20 : 100, rng);
    std::printf("\n");
    smallCalls(e, quick ? 50 : 400);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "vk_probe: %s\n", ex.what());
    return 1;
  }
  return 0;
}
