// vkrot_bench: vkrot's paths against the memory-bandwidth limit and the CPU peers, in one run.
//
//   vkrot_bench                      full run (N = 1K, 64K, 1M, 8M, 32M; see BENCHMARKS.md)
//   vkrot_bench --json bench.json    the same, also written as JSON (scripts/plot-bench.py)
//   vkrot_bench --quick              tiny N, one repetition: the ctest smoke test
//   vkrot_bench --help               every flag (--sizes, --reps, --ops, --paths, ...)
//
// For each operation and N it prints one table: the in-place stream limit on 1 thread and on all
// threads, the glm and Eigen loops, vkrot's scalar reference (Backend::Cpu), every usable Vulkan
// device (on a CPU device such as lavapipe also with the plain one-point-per-invocation kernels,
// the baseline of the device-tuned ones) and Backend::CpuFast. Before timing, every path runs once on a
// small batch and is compared with vkrot::ref in double, so nothing wrong is timed as fast.
// Then the Vulkan fixed costs: Engine creation, the first call of each kernel (cold and warm
// pipeline cache), a 64-point call, and an empty submit + fence wait below the Engine.
// See harness.hpp for why this is a custom harness rather than Google Benchmark.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "concurrency.hpp"
#include "convert_rows.hpp"
#include "maths_rows.hpp"
#include "spline_rows.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "harness.hpp"
#include "isa.hpp"
#include "peers.hpp"
#include "report.hpp"
#include "vkrot/engine.hpp"

namespace {

using namespace bench;
namespace ref = vkrot::ref;

// ---- the operations

enum class Op { RotateXyz, RotateXyzw, RodriguesXyz, Slerp };
constexpr Op kAllOps[] = {Op::RotateXyz, Op::RotateXyzw, Op::RodriguesXyz, Op::Slerp};

const OpInfo& info(Op op) {
  // Bytes per element that a pass must read and write: in place 12 + 12 (xyz), 16 + 16 (xyzw);
  // slerp reads q0, q1, t and writes out: 16 + 16 + 4 + 16.
  static const OpInfo kInfo[] = {
      {"rotate-xyz", "rotate by one quaternion, packed xyz, in place", 24},
      {"rotate-xyzw", "rotate by one quaternion, xyzw (vec4), in place", 32},
      {"rodrigues-xyz", "Rodrigues by one axis-angle, packed xyz, in place", 24},
      {"slerp", "element-wise slerp out[i] = slerp(q0[i], q1[i], t[i])", 52},
  };
  return kInfo[static_cast<int>(op)];
}

// The uniform parameters (arbitrary, fixed).
const glm::quat kQuat = ref::normalize(ref::quatFromWxyz(0.8f, 0.2f, -0.4f, 0.3f));
const glm::vec3 kAxis(1.0f, 2.0f, 3.0f);
constexpr float kAngle = 0.7f;

// The buffers of one operation at one N.
struct Data {
  std::vector<glm::vec3> xyz;
  std::vector<glm::vec4> xyzw;
  std::vector<glm::quat> q0, q1, out;
  std::vector<float> t;
};

// splitmix64: fast enough to fill 32 M elements in well under a second.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  float uniform(float lo, float hi) {
    state_ += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * static_cast<float>(z >> 40) * 0x1p-24f;
  }
  glm::quat unitQuat() {
    for (;;) {
      const glm::quat q =
          ref::quatFromXyzw(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      const float n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
      if (n2 > 1e-3f && n2 <= 1.0f) return ref::normalize(q);
    }
  }

 private:
  std::uint64_t state_;
};

void fill(Op op, std::size_t n, Data& d, std::uint64_t seed) {
  Random rng(seed);
  d = Data();
  switch (op) {
    case Op::RotateXyz:
    case Op::RodriguesXyz:
      d.xyz.resize(n);
      for (auto& p : d.xyz) p = {rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10)};
      break;
    case Op::RotateXyzw:
      d.xyzw.resize(n);
      for (auto& p : d.xyzw)
        p = {rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(0, 1)};
      break;
    case Op::Slerp:
      d.q0.resize(n);
      d.q1.resize(n);
      d.t.resize(n);
      d.out.assign(n, glm::quat());
      for (std::size_t i = 0; i < n; ++i) {
        d.q0[i] = rng.unitQuat();
        d.q1[i] = rng.unitQuat();
        d.t[i] = rng.uniform(0, 1);
      }
      break;
  }
}

void runEngine(vkrot::Engine& engine, Op op, Data& d) {
  switch (op) {
    case Op::RotateXyz: engine.rotate(kQuat, d.xyz); break;
    case Op::RotateXyzw: engine.rotate(kQuat, d.xyzw); break;
    case Op::RodriguesXyz: engine.rotateAxisAngle(glm::dvec3(kAxis), double(kAngle), d.xyz); break;
    case Op::Slerp: engine.slerp(d.q0, d.q1, d.t, d.out); break;
  }
}

// ---- the paths

struct Path {
  std::string id, name;
  RowKind kind = RowKind::Peer;
  unsigned threads = 1;
  std::function<void(Data&)> pass;
  std::string note;
  std::int64_t target = 0;  // a Highway target forced while this path runs (--isa), 0: none
};

// An Engine measured as a path: the Backend::Cpu reference, each Vulkan device, CpuFast.
struct EnginePath {
  std::string id, name;
  RowKind kind;
  unsigned threads;  // 0: the backend decides (lavapipe: LP_NUM_THREADS, default all cores)
  std::shared_ptr<vkrot::Engine> engine;
  std::int64_t target = 0;  // as Path::target
};

// The CPU fast path as a row, and what Backend::Auto picks, as a note.
// With --isa, one more row per target, the same engine with that target forced.
void addCpuEngines(std::vector<EnginePath>& engines, std::vector<std::string>& notes,
                   const std::vector<IsaTarget>& isas, unsigned threads) {
  vkrot::EngineOptions options;
  options.backend = vkrot::Backend::CpuFast;
  options.threads = threads;
  try {
    auto engine = std::make_shared<vkrot::Engine>(options);
    engines.push_back(
        {"vkrot-cpufast", "vkrot CpuFast: " + engine->describe(), RowKind::Vkrot, 0, engine});
    for (const IsaTarget& isa : isas) {
      const ForcedTarget forced(isa.bits);
      std::string id = "vkrot-cpufast-" + isa.name;
      std::transform(id.begin(), id.end(), id.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      engines.push_back({id, "vkrot CpuFast forced " + isa.name + ": " + engine->describe(),
                         RowKind::Vkrot, 0, engine, isa.bits});
    }
  } catch (const vkrot::Error& e) {
    notes.push_back(std::string("Backend::CpuFast could not be created: ") + e.what());
  }
  options.backend = vkrot::Backend::Auto;
  try {
    notes.push_back("Backend::Auto picks: " + vkrot::Engine(options).describe());
  } catch (const vkrot::Error& e) {
    notes.push_back(std::string("Backend::Auto could not be created: ") + e.what());
  }
}

std::vector<Path> pathsFor(Op op, const std::vector<EnginePath>& engines) {
  using namespace bench::peers;
  const glm::quat q = kQuat;
  std::vector<Path> paths;
  const auto peer = [&](std::string id, std::string name, std::function<void(Data&)> pass) {
    paths.push_back({std::move(id), std::move(name), RowKind::Peer, 1, std::move(pass), {}});
  };
  // The glm and Eigen loops again, built with -O3 -march=native (bench/peers_native.cpp).
  const auto native = [&](std::string id, std::string name, std::function<void(Data&)> pass) {
    peer(id + "-native", name + " [-O3 -march=native]", std::move(pass));
  };
  namespace nat = bench::peers_native;
  switch (op) {
    case Op::RotateXyz:
      peer("glm", "glm: p = quat * vec3", [=](Data& d) { glmRotate(q, std::span(d.xyz)); });
      native("glm", "glm: p = quat * vec3", [=](Data& d) { nat::glmRotate(q, std::span(d.xyz)); });
      native("eigen-quat", "Eigen: col = Quaternionf * col",
             [=](Data& d) { nat::eigenQuatRotate(q, std::span(d.xyz)); });
      native("eigen-matrix", "Eigen: Matrix3f * Map<Matrix3Xf>",
             [=](Data& d) { nat::eigenMatrixRotate(q, std::span(d.xyz)); });
      peer("eigen-quat", "Eigen: col = Quaternionf * col",
           [=](Data& d) { eigenQuatRotate(q, std::span(d.xyz)); });
      peer("eigen-matrix", "Eigen: Matrix3f * Map<Matrix3Xf>",
           [=](Data& d) { eigenMatrixRotate(q, std::span(d.xyz)); });
      break;
    case Op::RotateXyzw:
      peer("glm", "glm: p = vec4(quat * vec3(p), p.w)",
           [=](Data& d) { glmRotate(q, std::span(d.xyzw)); });
      peer("eigen-quat", "Eigen: Quaternionf * col, OuterStride<4>",
           [=](Data& d) { eigenQuatRotate(q, std::span(d.xyzw)); });
      peer("eigen-matrix", "Eigen: Matrix3f * Map<3Xf, OuterStride<4>>",
           [=](Data& d) { eigenMatrixRotate(q, std::span(d.xyzw)); });
      peer("eigen-matrix4", "Eigen: Matrix4f * Map<Matrix4Xf>",
           [=](Data& d) { eigenMatrix4Rotate(q, std::span(d.xyzw)); });
      native("glm", "glm: p = vec4(quat * vec3(p), p.w)",
             [=](Data& d) { nat::glmRotate(q, std::span(d.xyzw)); });
      native("eigen-quat", "Eigen: Quaternionf * col, OuterStride<4>",
             [=](Data& d) { nat::eigenQuatRotate(q, std::span(d.xyzw)); });
      native("eigen-matrix", "Eigen: Matrix3f * Map<3Xf, OuterStride<4>>",
             [=](Data& d) { nat::eigenMatrixRotate(q, std::span(d.xyzw)); });
      native("eigen-matrix4", "Eigen: Matrix4f * Map<Matrix4Xf>",
             [=](Data& d) { nat::eigenMatrix4Rotate(q, std::span(d.xyzw)); });
      break;
    case Op::RodriguesXyz:
      peer("glm-matrix", "glm: mat3(rotate(angle, axis)) * p",
           [](Data& d) { glmMatrixRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      peer("glm-formula", "glm: Rodrigues formula, sin/cos hoisted",
           [](Data& d) { glmFormulaRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      peer("eigen-matrix", "Eigen: AngleAxisf matrix * Map<Matrix3Xf>",
           [](Data& d) { eigenMatrixRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      native("glm-matrix", "glm: mat3(rotate(angle, axis)) * p",
             [](Data& d) { nat::glmMatrixRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      native("glm-formula", "glm: Rodrigues formula, sin/cos hoisted",
             [](Data& d) { nat::glmFormulaRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      native("eigen-matrix", "Eigen: AngleAxisf matrix * Map<Matrix3Xf>",
             [](Data& d) { nat::eigenMatrixRodrigues(kAxis, kAngle, std::span(d.xyz)); });
      break;
    case Op::Slerp:
      peer("glm", "glm::slerp(q0, q1, t)", [](Data& d) { glmSlerp(d.q0, d.q1, d.t, d.out); });
      peer("eigen-quat", "Eigen: q0.slerp(t, q1)",
           [](Data& d) { eigenSlerp(d.q0, d.q1, d.t, d.out); });
      native("glm", "glm::slerp(q0, q1, t)", [](Data& d) { nat::glmSlerp(d.q0, d.q1, d.t, d.out); });
      native("eigen-quat", "Eigen: q0.slerp(t, q1)",
             [](Data& d) { nat::eigenSlerp(d.q0, d.q1, d.t, d.out); });
      break;
  }
  for (const EnginePath& e : engines) {
    auto engine = e.engine;
    paths.push_back({e.id,
                     e.name,
                     e.kind,
                     e.threads,
                     [engine, op](Data& d) { runEngine(*engine, op, d); },
                     {},
                     e.target});
  }
  return paths;
}

// ---- checks: each path once on a small batch against vkrot::ref in double

struct Check {
  double maxError = 0;
  double tolerance = 0;
  bool ok = true;
};

double relError(const glm::vec3& got, const glm::dvec3& want) {
  const glm::dvec3 e = glm::abs(glm::dvec3(got) - want);
  const double err = std::max({e.x, e.y, e.z}) / std::max(1.0, glm::length(want));
  return std::isfinite(err) ? err : std::numeric_limits<double>::infinity();
}

Check check(Op op, const Path& path, std::size_t n) {
  Data in, d;
  fill(op, n, in, 12345);
  d = in;
  {
    const ForcedTarget forced(path.target);
    path.pass(d);
  }
  Check c;
  // A sanity bound that catches a wrong layout, order or sign, not ULPs (the test suite does
  // accuracy). Every path measured so far is within 2e-7; the fixed-seed random pairs stay away
  // from θ ≈ 0, where the acos-based slerps of glm and Eigen lose digits.
  c.tolerance = 1e-5;
  const ref::Quat<double> dq(kQuat);
  for (std::size_t i = 0; i < n; ++i) {
    double err = 0;
    switch (op) {
      case Op::RotateXyz: err = relError(d.xyz[i], ref::rotate(dq, glm::dvec3(in.xyz[i]))); break;
      case Op::RotateXyzw:
        err = relError(glm::vec3(d.xyzw[i]), ref::rotate(dq, glm::dvec3(glm::vec3(in.xyzw[i]))));
        if (d.xyzw[i].w != in.xyzw[i].w) err = std::numeric_limits<double>::infinity();
        break;
      case Op::RodriguesXyz:
        err = relError(d.xyz[i], ref::rodriguesRotate(glm::dvec3(kAxis), double(kAngle),
                                                      glm::dvec3(in.xyz[i])));
        break;
      case Op::Slerp: {
        const auto want =
            ref::slerp(ref::Quat<double>(in.q0[i]), ref::Quat<double>(in.q1[i]), double(in.t[i]));
        const glm::dvec4 e = glm::abs(glm::dvec4(d.out[i].x, d.out[i].y, d.out[i].z, d.out[i].w) -
                                      glm::dvec4(want.x, want.y, want.z, want.w));
        err = std::max({e.x, e.y, e.z, e.w});
        if (!std::isfinite(err)) err = std::numeric_limits<double>::infinity();
        break;
      }
    }
    c.maxError = std::max(c.maxError, err);
  }
  c.ok = c.maxError <= c.tolerance;
  return c;
}

// ---- the limit

// In-place stream over `floats` floats (the same bytes per pass as the operation), memoised:
// rotate-xyz and Rodrigues share their buffer sizes.
Timing measureLimit(std::size_t floats, unsigned threads, const TimingOptions& timing) {
  static std::map<std::pair<std::size_t, unsigned>, Timing> memo;
  const auto key = std::make_pair(floats, threads);
  if (auto it = memo.find(key); it != memo.end()) return it->second;
  std::vector<float> buffer(floats, 1.0f);
  static volatile float one = 1.0f;  // opaque: the multiply cannot be folded away
  const float k = one;
  Timing t = measure(
      [&](int passes) { peers::streamScaleThreads(buffer.data(), floats, k, threads, passes); },
      timing);
  memo[key] = t;
  return t;
}

// ---- Vulkan fixed costs

Timing fromSamples(std::vector<double> samples) {
  Timing t;
  t.seconds = std::move(samples);
  t.repsRequested = static_cast<int>(t.seconds.size());
  summarise(t);
  return t;
}

std::string makeTempDir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary directory");
  return pattern;
}

void measureFixedCosts(const vkrot::DeviceInfo& device, int warmEngines,
                       const TimingOptions& timing, Report& report) {
  const std::string selector = std::to_string(device.index);
  const std::string cacheDir = makeTempDir("vkrot-bench-pipeline-cache-");
  const std::string coldNote = "first Engine in this process, empty pipelineCacheDir";
  const std::string warmNote = "a later Engine on the pipelineCacheDir the previous one wrote";

  std::vector<double> creation;
  std::map<Op, std::vector<double>> first;
  std::unique_ptr<vkrot::Engine> last;
  for (int e = 0; e <= warmEngines; ++e) {
    vkrot::EngineOptions options;
    options.backend = vkrot::Backend::Vulkan;
    options.device = selector;
    options.pipelineCacheDir = cacheDir;
    last.reset();  // the previous Engine is gone (and has saved its cache) before the next starts
    const double t0 = nowSeconds();
    auto engine = std::make_unique<vkrot::Engine>(options);
    creation.push_back(nowSeconds() - t0);
    for (Op op : kAllOps) {
      Data d;
      fill(op, 64, d, 1);
      const double t1 = nowSeconds();
      runEngine(*engine, op, d);
      first[op].push_back(nowSeconds() - t1);
    }
    last = std::move(engine);
  }

  const auto add = [&](std::string id, std::string what, Timing t, std::string note) {
    report.fixed.push_back(
        {device.name, std::move(id), std::move(what), std::move(t), std::move(note)});
  };
  add("engine-create-first", "Engine creation (instance + device), first in process",
      fromSamples({creation[0]}), "after listDevices() loaded the driver");
  if (creation.size() > 1) {
    add("engine-create", "Engine creation (instance + device)",
        fromSamples(std::vector<double>(creation.begin() + 1, creation.end())), "");
  }

  std::map<Op, double> steady;
  for (Op op : kAllOps) {
    Data d;
    fill(op, 64, d, 1);
    Timing t = measure(
        [&](int passes) {
          for (int i = 0; i < passes; ++i) runEngine(*last, op, d);
        },
        timing);
    steady[op] = t.median;
    add("call-64:" + info(op).key, "64-element call through the Engine: " + info(op).key, t,
        "steady state");
  }
  for (Op op : kAllOps) {
    const auto over = [&](double s) {
      std::ostringstream o;
      o.precision(3);
      o << (s - steady[op]) * 1e3 << " ms over a steady call";
      return o.str();
    };
    Timing cold = fromSamples({first[op][0]});
    add("first-call-cold:" + info(op).key, "first call, cold pipeline cache: " + info(op).key, cold,
        coldNote + "; " + over(cold.median));
    if (first[op].size() > 1) {
      Timing warm = fromSamples(std::vector<double>(first[op].begin() + 1, first[op].end()));
      add("first-call-warm:" + info(op).key, "first call, warm pipeline cache: " + info(op).key,
          warm, warmNote + "; " + over(warm.median));
    }
  }
  last.reset();
  if (!cacheDir.empty()) std::filesystem::remove_all(cacheDir);

  // Below the Engine: the cost of one round trip to the queue.
  vkrot::gpu::ContextOptions contextOptions;
  contextOptions.device = selector;
  vkrot::gpu::Context context(contextOptions);
  {
    vk::raii::Fence fence(context.device(), vk::FenceCreateInfo());
    const auto submitEmpty = [&](int passes) {
      for (int i = 0; i < passes; ++i) {
        context.queue().submit({}, *fence);  // no command buffer: only the fence is signalled
        (void)context.device().waitForFences(*fence, VK_TRUE,
                                             std::numeric_limits<std::uint64_t>::max());
        context.device().resetFences(*fence);
      }
    };
    add("empty-submit", "vkQueueSubmit with no command buffer + fence wait + reset",
        measure(submitEmpty, timing), "");
  }
  {
    vkrot::gpu::Commands commands(context);
    const auto submitRecorded = [&](int passes) {
      for (int i = 0; i < passes; ++i) {
        commands.begin();
        commands.submitAndWait();
      }
    };
    add("empty-command-buffer", "gpu::Commands begin + submitAndWait (barrier only)",
        measure(submitRecorded, timing), "");
  }
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

nlohmann::json deviceJson(const vkrot::DeviceInfo& d) {
  return {{"index", d.index},
          {"name", d.name},
          {"type", d.type},
          {"driver", d.driver},
          {"api", vkrot::apiVersionString(d.apiVersion)},
          {"usable", d.usable},
          {"rejected", d.rejected},
          {"max_storage_buffer_range", d.maxStorageBufferRange},
          {"subgroup_size", d.subgroupSize}};
}

int run(int argc, char** argv) {
  CLI::App app(
      "vkrot_bench: vkrot's paths against the bandwidth limit and the CPU peers (see "
      "BENCHMARKS.md)");
  bool quick = false, skipFixed = false;
  std::string sizesText = "1K,64K,1M,8M,32M", opsText, pathsText, jsonPath, isaText;
  TimingOptions timing;
  double minSampleMs = 20;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  int warmEngines = 5, fixedReps = 11;
  std::size_t checkN = 4099;
  app.add_flag("--quick", quick, "tiny N and one repetition: a smoke test, not a measurement");
  app.add_option("--sizes", sizesText, "element counts, comma-separated, K/M = 2^10/2^20")
      ->capture_default_str();
  app.add_option("--reps", timing.reps, "repetitions per row (median reported)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option(
      "--ops", opsText,
      "operations, comma-separated: rotate-xyz,rotate-xyzw,rodrigues-xyz,slerp (default all)");
  app.add_option("--paths", pathsText,
                 "only paths whose id or name contains one of these comma-separated words (limits "
                 "always run)");
  app.add_option("--json", jsonPath, "also write the results as JSON to this file");
  app.add_option("--isa", isaText,
                 "also time the CPU fast path on each of these SIMD targets, forced one at a time: "
                 "comma-separated avx3 (avx512), avx2, sse4, ssse3, scalar (the x86-64 "
                 "baseline), or all (every one this CPU runs)");
  app.add_option("--threads", threads, "threads of the all-threads bandwidth limit and of the CPU fast path")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--min-sample-ms", minSampleMs,
                 "a repetition repeats passes until it lasts this long")
      ->capture_default_str();
  app.add_option("--budget-s", timing.budgetSeconds,
                 "per row: fewer repetitions (at least 3) beyond this many seconds")
      ->capture_default_str();
  app.add_option("--warm-engines", warmEngines,
                 "Engines created after the first, for creation and warm first-call times")
      ->capture_default_str();
  app.add_flag("--skip-fixed", skipFixed, "skip the Vulkan fixed costs");
  std::string mesaCache = "fresh";
  app.add_option("--mesa-cache", mesaCache,
                 "Mesa's on-disk shader cache: fresh (an empty temporary one, so 'cold' is cold), "
                 "disable, or keep (the user's)")
      ->check(CLI::IsMember({"fresh", "disable", "keep"}))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (quick) {
    if (!app.count("--sizes")) sizesText = "1K";
    if (!app.count("--reps")) timing.reps = 1;
    if (!app.count("--min-sample-ms")) minSampleMs = 1;
    if (!app.count("--warm-engines")) warmEngines = 1;
    fixedReps = 1;
    timing.minReps = 1;
  }
  timing.minSampleSeconds = minSampleMs / 1e3;
  TimingOptions fixedTiming = timing;
  fixedTiming.reps = quick ? 1 : fixedReps;

  std::vector<std::size_t> sizes;
  for (const auto& s : splitList(sizesText)) sizes.push_back(parseSize(s));
  std::vector<IsaTarget> isas;
  try {
    isas = parseIsaList(isaText);
  } catch (const std::exception& e) {
    std::cerr << "vkrot_bench: " << e.what() << "\n";
    return 2;
  }
  std::vector<Op> ops;
  for (const auto& name : splitList(opsText)) {
    const auto it = std::find_if(std::begin(kAllOps), std::end(kAllOps),
                                 [&](Op op) { return info(op).key == name; });
    if (it == std::end(kAllOps)) {
      std::cerr << "vkrot_bench: unknown operation '" << name
                << "' (rotate-xyz, rotate-xyzw, rodrigues-xyz, slerp)\n";
      return 2;
    }
    ops.push_back(*it);
  }
  if (ops.empty()) ops.assign(std::begin(kAllOps), std::end(kAllOps));
  const auto filters = splitList(pathsText);
  const auto wanted = [&](const Path& p) {
    if (filters.empty()) return true;
    return std::any_of(filters.begin(), filters.end(), [&](const std::string& f) {
      return p.id.find(f) != std::string::npos || p.name.find(f) != std::string::npos;
    });
  };

  // Mesa (lavapipe, radv, anv) keeps compiled shaders in ~/.cache/mesa_shader_cache, so the
  // "cold" first call of a kernel would be cold only on the very first run on a machine. Point it
  // at an empty directory before the driver is loaded (it reads the variable then).
  std::string mesaCacheDir;
  if (mesaCache == "fresh") {
    mesaCacheDir = makeTempDir("vkrot-bench-mesa-cache-");
    setenv("MESA_SHADER_CACHE_DIR", mesaCacheDir.c_str(), 1);
    unsetenv("MESA_SHADER_CACHE_DISABLE");
  } else if (mesaCache == "disable") {
    setenv("MESA_SHADER_CACHE_DISABLE", "true", 1);
  }
  struct RemoveDir {
    std::string dir;
    ~RemoveDir() {
      std::error_code ignored;
      if (!dir.empty()) std::filesystem::remove_all(dir, ignored);
    }
  } removeMesaCache{mesaCacheDir};

  const double start = nowSeconds();
  Report report;
  report.machine = machineInfo();
  report.loadStart = loadAverage();
  report.pressureStart = cpuPressure();
  report.environment = relevantEnvironment();
  for (Op op : ops) report.ops.push_back(info(op));
  report.config = {{"sizes", sizes},
                   {"reps", timing.reps},
                   {"min_sample_ms", minSampleMs},
                   {"budget_s", timing.budgetSeconds},
                   {"threads", threads},
                   {"quick", quick},
                   {"check_elements", checkN},
                   {"fixed_reps", fixedTiming.reps},
                   {"warm_engines", warmEngines},
                   {"isa", isaText}};
  if (quick)
    report.notes.push_back(
        "--quick: a smoke test with tiny N and one repetition, not a measurement");
  report.notes.push_back(
      mesaCache == "fresh"
          ? "Mesa's shader cache: a fresh, empty temporary directory (--mesa-cache fresh)"
      : mesaCache == "disable"
          ? "Mesa's shader cache: disabled (--mesa-cache disable)"
          : "Mesa's shader cache: the user's (--mesa-cache keep): cold first calls may be warm");
  for (const auto& e : report.environment) {
    if (e.rfind("VK_INSTANCE_LAYERS=", 0) == 0 || e.rfind("VK_LOADER_LAYERS_ENABLE=", 0) == 0) {
      report.notes.push_back("a Vulkan layer is enabled through the environment (" + e +
                             "): Vulkan timings include it");
    }
  }

  std::vector<vkrot::DeviceInfo> devices;
  try {
    devices = vkrot::listDevices();
  } catch (const vkrot::Error& e) {
    report.notes.push_back(std::string("no Vulkan: ") + e.what());
  }
  for (const auto& d : devices) report.devices.push_back(deviceJson(d));

  std::vector<EnginePath> engines;
  {
    vkrot::EngineOptions options;
    options.backend = vkrot::Backend::Cpu;
    engines.push_back({"vkrot-cpu", "vkrot Backend::Cpu (scalar reference)", RowKind::Reference, 1,
                       std::make_shared<vkrot::Engine>(options)});
  }
  addCpuEngines(engines, report.notes, isas, threads);
  printHeader(std::cout, report);

  for (const auto& d : devices) {
    if (!d.usable) continue;
    // A usable device that fails is reported and makes the exit status 1, but the other paths
    // are still measured.
    try {
      if (!skipFixed) {
        std::cerr << "... Vulkan fixed costs on " << d.name << "\n";
        measureFixedCosts(d, warmEngines, fixedTiming, report);
      }
      vkrot::EngineOptions options;
      options.backend = vkrot::Backend::Vulkan;
      options.device = std::to_string(d.index);
      // "llvmpipe (LLVM 15.0.6, 256 bits)" -> "llvmpipe": the header names the device in full.
      const std::string shortName = d.name.substr(0, d.name.find(" ("));
      engines.push_back({"vkrot-vulkan-" + std::to_string(d.index),
                         "vkrot Vulkan [" + std::to_string(d.index) + "] " + shortName,
                         RowKind::Vkrot, 0, std::make_shared<vkrot::Engine>(options)});
      if (d.type == "CPU") {
        // The baseline the device-tuned kernels are measured against on a CPU device.
        options.forcePlainKernels = true;
        engines.push_back({"vkrot-vulkan-plain-" + std::to_string(d.index),
                           "vkrot Vulkan [" + std::to_string(d.index) + "] " + shortName +
                               ", plain one-point-per-invocation kernels",
                           RowKind::Reference, 0, std::make_shared<vkrot::Engine>(options)});
      }
    } catch (const std::exception& e) {
      report.notes.push_back("FAILED on Vulkan device " + std::to_string(d.index) + " (" + d.name +
                             "): " + e.what());
      std::cerr << "vkrot_bench: " << report.notes.back() << "\n";
      report.allChecksOk = false;
    }
  }
  printFixedCosts(std::cout, report.fixed);

  for (Op op : ops) {
    std::vector<Path> paths = pathsFor(op, engines);
    std::erase_if(paths, [&](const Path& p) { return !wanted(p); });
    std::map<std::string, Check> checks;
    for (const Path& p : paths) {
      checks[p.id] = check(op, p, checkN);
      report.allChecksOk &= checks[p.id].ok;
    }
    for (std::size_t n : sizes) {
      std::cerr << "... " << info(op).key << " N=" << sizeLabel(n) << "\n";
      std::vector<Row> rows;
      const auto row = [&](std::string id, std::string name, RowKind kind, unsigned th) {
        Row r;
        r.op = info(op).key;
        r.n = n;
        r.pathId = std::move(id);
        r.path = std::move(name);
        r.kind = kind;
        r.threads = th;
        r.bytesPerPoint = info(op).bytesPerPoint;
        return r;
      };
      // The limit moves the operation's bytes per pass: an in-place buffer of half of them.
      const auto limitFloats =
          static_cast<std::size_t>(info(op).bytesPerPoint / 2 / sizeof(float) * double(n));
      for (unsigned th : {1u, threads}) {
        if (th == 1 && threads == 1 && !rows.empty()) break;
        Row r = row(th == 1 ? "limit-1t" : "limit-all",
                    "limit: in-place stream r+w, " + std::to_string(th) +
                        (th == 1 ? " thread" : " threads"),
                    RowKind::Limit, th);
        r.timing = measureLimit(limitFloats, th, timing);
        rows.push_back(std::move(r));
      }
      Data d;
      fill(op, n, d, 1);
      for (const Path& p : paths) {
        Row r = row(p.id, p.name, p.kind, p.threads);
        const ForcedTarget forced(p.target);
        r.timing = measure(
            [&](int passes) {
              for (int i = 0; i < passes; ++i) p.pass(d);
            },
            timing);
        const Check& c = checks[p.id];
        r.checked = true;
        r.checkOk = c.ok;
        r.checkError = c.maxError;
        r.checkTolerance = c.tolerance;
        r.note = p.note;
        rows.push_back(std::move(r));
      }
      finalise(rows);
      printTable(std::cout, info(op), n, rows);
      report.rows.insert(report.rows.end(), rows.begin(), rows.end());
    }
  }

  report.loadEnd = loadAverage();
  report.pressureEnd = cpuPressure();
  report.wallSeconds = nowSeconds() - start;
  printSummary(std::cout, report);
  printIsaTargets(std::cout, report, threads);
  std::cout << "\nat end: load average " << report.loadEnd << ", CPU pressure "
            << report.pressureEnd << "; wall time " << report.wallSeconds << " s"
            << (report.allChecksOk ? "" : "; SOME CHECKS FAILED (see the check column)") << "\n";
  if (!jsonPath.empty()) {
    std::ofstream out(jsonPath);
    out << toJson(report).dump(1) << "\n";
    if (!out) {
      std::cerr << "vkrot_bench: cannot write " << jsonPath << "\n";
      return 1;
    }
  }
  return report.allChecksOk ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // The many-callers rows (bench/concurrency.cpp): `vkrot_bench --concurrency [--quick]`.
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (std::find(args.begin(), args.end(), "--concurrency") != args.end()) {
      return bench::runConcurrency(std::find(args.begin(), args.end(), "--quick") != args.end());
    }
    // The conversion rows (bench/convert_rows.cpp): `vkrot_bench --convert [--quick] [--sizes N]`.
    if (std::find(args.begin(), args.end(), "--convert") != args.end()) return bench::runConvertRows(args);
    // Mean, Kabsch and keyframe slerp (bench/maths_rows.cpp): `vkrot_bench --maths [--quick] [--sizes N]`.
    if (std::find(args.begin(), args.end(), "--maths") != args.end()) return bench::runMathsRows(args);
    // The rotation spline (bench/spline_rows.cpp): `vkrot_bench --spline [--quick] [--sizes N]`.
    if (std::find(args.begin(), args.end(), "--spline") != args.end()) return bench::runSplineRows(args);
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "vkrot_bench: " << e.what() << "\n";
    return 1;
  }
}
