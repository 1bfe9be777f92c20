#include "harness.hpp"

#include <sys/resource.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace bench {

double nowSeconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

namespace {

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

void summarise(Timing& timing) {
  std::vector<double> s = timing.seconds;
  if (s.empty()) return;
  std::sort(s.begin(), s.end());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(s.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, s.size() - 1);
    return s[lo] + (s[hi] - s[lo]) * (pos - static_cast<double>(lo));
  };
  timing.min = s.front();
  timing.max = s.back();
  timing.median = quantile(0.5);
  timing.q1 = quantile(0.25);
  timing.q3 = quantile(0.75);
}

Timing measure(const std::function<void(int passes)>& run, const TimingOptions& options) {
  const auto timed = [&](int passes) {
    const double start = nowSeconds();
    run(passes);
    return nowSeconds() - start;
  };
  Timing timing;
  timing.repsRequested = options.reps;
  // Calibrate: grow the passes per repetition until one lasts minSampleSeconds. Growing by
  // measurement rather than from one pass's time matters where a call has a fixed cost (thread
  // start-up in the all-threads stream, a submit in the Vulkan paths).
  constexpr int kMaxPasses = 1 << 24;
  int passes = 1;
  timed(1);                // warm-up: first touches, a pipeline compiled on first use
  double rep = timed(1);   // calibration starts from a warm pass
  while (rep < options.minSampleSeconds && passes < kMaxPasses) {
    const double grow =
        std::clamp(1.2 * options.minSampleSeconds / std::max(rep, 1e-9), 1.5, 100.0);
    passes = static_cast<int>(std::min<double>(kMaxPasses, std::ceil(passes * grow)));
    rep = timed(passes);
  }
  timing.passesPerRep = passes;
  int reps = options.reps;
  if (rep * reps > options.budgetSeconds) {
    reps = std::max(std::min(options.minReps, options.reps),
                    static_cast<int>(options.budgetSeconds / rep));
  }
  const double cpu0 = processCpuSeconds(), wall0 = nowSeconds();
  for (int r = 0; r < reps; ++r)
    timing.seconds.push_back(timed(timing.passesPerRep) / timing.passesPerRep);
  timing.cpuPerWall = (processCpuSeconds() - cpu0) / std::max(nowSeconds() - wall0, 1e-9);
  summarise(timing);
  return timing;
}

namespace {

std::string readFirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

}  // namespace

MachineInfo machineInfo() {
  MachineInfo m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, family, model, stepping, flags;
  while (std::getline(cpuinfo, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      if (!m.cpuModel.empty()) break;  // the first processor's block is enough
      continue;
    }
    const std::string key = trim(line.substr(0, colon));
    const std::string value = trim(line.substr(colon + 1));
    if (key == "model name") m.cpuModel = value;
    if (key == "cpu family") family = value;
    if (key == "model") model = value;
    if (key == "stepping") stepping = value;
    if (key == "flags") flags = " " + value + " ";
  }
  std::ostringstream detail;
  detail << "family " << family << " model " << model << " stepping " << stepping;
  std::string caches;
  for (int i = 0; i < 8; ++i) {
    const std::string dir = "/sys/devices/system/cpu/cpu0/cache/index" + std::to_string(i) + "/";
    const std::string size = readFirstLine(dir + "size");
    if (size.empty()) break;
    const std::string type = readFirstLine(dir + "type");
    if (type == "Instruction") continue;
    caches +=
        (caches.empty() ? "" : ", ") + std::string("L") + readFirstLine(dir + "level") + " " + size;
  }
  if (!caches.empty()) detail << "; per core: " << caches;
  std::string simd;
  for (const char* f : {"sse4_2", "avx", "avx2", "fma", "avx512f"}) {
    if (flags.find(std::string(" ") + f + " ") != std::string::npos)
      simd += std::string(simd.empty() ? "" : " ") + f;
  }
  if (!simd.empty()) detail << "; has " << simd << " (unused by this build: no -march)";
  m.cpuDetail = detail.str();
  if (m.cpuModel.empty()) m.cpuModel = "unknown CPU";

  m.logicalCpus = std::thread::hardware_concurrency();
  std::ifstream meminfo("/proc/meminfo");
  while (std::getline(meminfo, line)) {
    if (line.rfind("MemTotal:", 0) == 0) {
      m.memoryGiB = std::strtod(line.c_str() + 9, nullptr) / (1024.0 * 1024.0);
      break;
    }
  }
  utsname u{};
  if (uname(&u) == 0) m.kernel = std::string(u.sysname) + " " + u.release;
#if defined(__clang__)
  m.compiler = std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  m.compiler = std::string("GCC ") + __VERSION__;
#else
  m.compiler = "unknown compiler";
#endif
  m.flags = VKROT_BENCH_CXX_FLAGS;
  m.buildType = VKROT_BENCH_BUILD_TYPE;
  return m;
}

std::string loadAverage() {
  std::istringstream in(readFirstLine("/proc/loadavg"));
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? std::string() : a + " " + b + " " + c;
}

std::string cpuPressure() {
  std::ifstream in("/proc/pressure/cpu");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("some ", 0) == 0) {
      const auto total = line.find(" total=");
      return line.substr(5, total == std::string::npos ? std::string::npos : total - 5);
    }
  }
  return {};
}

std::vector<std::string> relevantEnvironment() {
  std::vector<std::string> out;
  for (const char* name :
       {"LP_NUM_THREADS", "VKROT_DEVICE", "VK_INSTANCE_LAYERS", "VK_LOADER_LAYERS_ENABLE",
        "VK_DRIVER_FILES", "VK_ICD_FILENAMES", "MESA_SHADER_CACHE_DISABLE", "MESA_SHADER_CACHE_DIR",
        "MESA_GLSL_CACHE_DISABLE", "XDG_CACHE_HOME"}) {
    if (const char* v = std::getenv(name)) out.push_back(std::string(name) + "=" + v);
  }
  return out;
}

std::string sizeLabel(std::size_t n) {
  if (n >= (1u << 20) && n % (1u << 20) == 0) return std::to_string(n >> 20) + "M";
  if (n >= (1u << 10) && n % (1u << 10) == 0) return std::to_string(n >> 10) + "K";
  return std::to_string(n);
}

std::size_t parseSize(const std::string& text) {
  std::size_t used = 0;
  const unsigned long long value = std::stoull(text, &used);
  std::string suffix = text.substr(used);
  std::size_t scale = 1;
  if (suffix == "K" || suffix == "k")
    scale = std::size_t(1) << 10;
  else if (suffix == "M" || suffix == "m")
    scale = std::size_t(1) << 20;
  else if (suffix == "G" || suffix == "g")
    scale = std::size_t(1) << 30;
  else if (!suffix.empty())
    throw std::invalid_argument("bad size suffix in '" + text + "'");
  if (value == 0) throw std::invalid_argument("size must be positive: '" + text + "'");
  return static_cast<std::size_t>(value) * scale;
}

std::size_t sizeArgument(const std::vector<std::string>& args, std::size_t fallback) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == "--sizes") fallback = parseSize(args[i + 1]);
  }
  return fallback;
}

}  // namespace bench
