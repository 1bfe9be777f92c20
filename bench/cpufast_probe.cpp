// A quick throughput check of the CPU fast path (not a benchmark suite, not a test): rotate by
// one quaternion at 32 M points (packed xyz and xyzw, in place) and element-wise slerp at 8 M,
// next to the machine's in-place read+write bandwidth measured in the same run
// (cpufast::measureInPlaceBandwidth) and to plain glm loops (glm::quat * vec3, glm::slerp) on
// one thread. Prints medians of a few repeats and the ratios.
//   cmake --build build --target cpufast_probe && build/bench/cpufast_probe [repeats] [target]
// (target: a Highway target name, e.g. AVX2, forced for the whole run; bench/isa.hpp).
#include <time.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "cpufast/bandwidth.hpp"
#include "isa.hpp"
#include "cpufast/cpufast.hpp"
#include "vkrot/engine.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// Median seconds of `repeats` runs of f (after one warm-up run).
template <class F>
double medianSeconds(int repeats, F&& f) {
  f();
  std::vector<double> s;
  for (int r = 0; r < repeats; ++r) {
    const auto start = Clock::now();
    f();
    s.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::sort(s.begin(), s.end());
  return s[s.size() / 2];
}

// The same with the calling thread's CPU time (for work on this thread only).
template <class F>
double medianCpuSeconds(int repeats, F&& f) {
  auto now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  f();
  std::vector<double> s;
  for (int r = 0; r < repeats; ++r) {
    const double start = now();
    f();
    s.push_back(now() - start);
  }
  std::sort(s.begin(), s.end());
  return s[s.size() / 2];
}

vkrot::Engine fastEngine(unsigned threads) {
  vkrot::EngineOptions o;
  o.backend = vkrot::Backend::CpuFast;
  o.threads = threads;
  return vkrot::Engine(o);
}

// Keeps results observable so the loops are not optimised away.
volatile float gSink;

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const auto isa = bench::parseIsaList(argc > 2 ? argv[2] : "");
  const bench::ForcedTarget forced(isa.empty() ? 0 : isa.front().bits);
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t nRotate = std::size_t(32) << 20, nSlerp = std::size_t(8) << 20;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1), ut(0, 1);
  const glm::quat q = glm::normalize(vkrot::ref::quatFromXyzw(0.3f, -0.5f, 0.2f, 0.8f));

  std::printf("%s; %u hardware threads; %d repeats, medians\n", fastEngine(0).describe().c_str(),
              hw, repeats);

  // Rotate, 32 M points, in place, against the in-place read+write bandwidth measured on the
  // same buffer with the same threads: cpufast::streamInPlace (x *= 1), alternating with the
  // kernel so that both see the same load on a shared machine.
  std::vector<glm::vec3> p3(nRotate);
  for (auto& p : p3) p = {u(rng), u(rng), u(rng)};
  std::vector<glm::vec4> p4(nRotate);
  for (std::size_t i = 0; i < nRotate; ++i) p4[i] = glm::vec4(p3[i], 1.0f);
  auto rotatePair = [&](const char* what, unsigned threads, float* data, std::size_t floats,
                        auto&& kernel) {
    vkrot::cpufast::ThreadPool pool(threads);
    std::vector<double> stream, rot;
    vkrot::cpufast::streamInPlace(pool, data, floats);
    kernel();
    for (int r = 0; r < repeats; ++r) {
      auto start = Clock::now();
      vkrot::cpufast::streamInPlace(pool, data, floats);
      stream.push_back(std::chrono::duration<double>(Clock::now() - start).count());
      start = Clock::now();
      kernel();
      rot.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    }
    std::sort(stream.begin(), stream.end());
    std::sort(rot.begin(), rot.end());
    const double bytes = 2.0 * double(floats) * sizeof(float);
    const double bw = bytes / stream[stream.size() / 2], kb = bytes / rot[rot.size() / 2];
    std::printf("%-40s %2u thr  %6.2f Gpts/s  %6.1f GB/s  bandwidth %6.1f GB/s  = %5.1f%%\n", what,
                threads, double(nRotate) / rot[rot.size() / 2] * 1e-9, kb * 1e-9, bw * 1e-9,
                100.0 * kb / bw);
    if (threads == 1) {
      std::printf("%-40s %2u thr  %6.2f Gpts/s of thread CPU time\n", what, threads,
                  double(nRotate) / medianCpuSeconds(repeats, kernel) * 1e-9);
    }
  };
  for (unsigned threads : {hw, 1u}) {
    vkrot::Engine e = fastEngine(threads);
    rotatePair("fast rotate packed xyz, in place", threads, &p3[0].x, 3 * nRotate,
               [&] { e.rotate(q, p3); });
    rotatePair("fast rotate xyzw, in place", threads, &p4[0].x, 4 * nRotate,
               [&] { e.rotate(q, p4); });
  }
  {
    vkrot::Engine e = fastEngine(hw);
    std::vector<glm::vec3> out3(nRotate);
    // Out of place moves 3 streams (read in, read out for ownership, write out) for the 2 counted.
    rotatePair("fast rotate packed xyz, out of place", hw, &p3[0].x, 3 * nRotate,
               [&] { e.rotate(q, vkrot::ConstPointSpan(p3), vkrot::PointSpan(out3)); });
    rotatePair("glm::quat * vec3 loop, packed, in place", 1, &p3[0].x, 3 * nRotate, [&] {
      for (auto& p : p3) p = q * p;
    });
  }

  // Slerp, 8 M, element-wise, t in [0, 1]. One thread is timed both by the wall clock and by
  // the thread's CPU time (which leaves out the time other processes took the core away).
  std::vector<glm::quat> q0(nSlerp), q1(nSlerp), out(nSlerp);
  std::vector<float> t(nSlerp);
  for (std::size_t i = 0; i < nSlerp; ++i) {
    q0[i] = glm::normalize(vkrot::ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng)));
    q1[i] = glm::normalize(vkrot::ref::quatFromXyzw(u(rng), u(rng), u(rng), u(rng)));
    t[i] = ut(rng);
  }
  auto glmLoop = [&] {
    for (std::size_t i = 0; i < nSlerp; ++i) out[i] = glm::slerp(q0[i], q1[i], t[i]);
    gSink = out[nSlerp / 2].w;
  };
  vkrot::Engine one = fastEngine(1), all = fastEngine(hw);
  auto fastLoop = [&] { one.slerp(q0, q1, t, out); };
  const double n = double(nSlerp);
  const double glmWall = n / medianSeconds(repeats, glmLoop),
               glmCpu = n / medianCpuSeconds(repeats, glmLoop);
  const double fastWall = n / medianSeconds(repeats, fastLoop),
               fastCpu = n / medianCpuSeconds(repeats, fastLoop);
  const double fastAll = n / medianSeconds(repeats, [&] { all.slerp(q0, q1, t, out); });
  std::printf("%-44s %6.1f M/s wall, %6.1f M/s cpu time\n", "glm::slerp loop, 1 thread",
              glmWall * 1e-6, glmCpu * 1e-6);
  std::printf("%-44s %6.1f M/s wall, %6.1f M/s cpu time  = %5.1fx / %5.1fx glm\n",
              "fast slerp element-wise, 1 thread", fastWall * 1e-6, fastCpu * 1e-6,
              fastWall / glmWall, fastCpu / glmCpu);
  std::printf("%-44s %6.1f M/s wall  = %5.1fx glm per thread\n",
              ("fast slerp element-wise, " + std::to_string(hw) + " threads").c_str(),
              fastAll * 1e-6, fastAll / glmWall / hw);
  const double arc = n / medianSeconds(repeats, [&] { one.slerp(q0[0], q1[0], t, out); });
  std::printf("%-44s %6.1f M/s wall\n", "fast slerp along one arc, 1 thread", arc * 1e-6);
  vkrot::EngineOptions ro;
  ro.backend = vkrot::Backend::Cpu;
  vkrot::Engine ref(ro);
  const double refRate = n / medianSeconds(1, [&] { ref.slerp(q0, q1, t, out); });
  std::printf("%-44s %6.1f M/s wall\n", "scalar reference slerp (Backend::Cpu)", refRate * 1e-6);
  return 0;
}
