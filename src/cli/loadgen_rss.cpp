// vkrot loadgen: the server's RSS sampled during the load (--server-pid, --max-rss-growth) and
// sustained OS1-128 frame streams (--frame-streams, --frame-shared). See loadgen_rss.hpp.
#include "loadgen_rss.hpp"

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <span>

#include "commands.hpp"
#include "flags.hpp"
#include "report.hpp"
#include "vkrot/client.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::cli {

using Clock = std::chrono::steady_clock;

std::uint64_t readVmRss(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10) * 1024;
  }
  return 0;
}

RssSampler::RssSampler(pid_t pid, double warmupSeconds) : pid_(pid), warmup_(warmupSeconds) {
  if (readVmRss(pid) == 0) {
    throw UsageError("--server-pid " + std::to_string(pid) + ": no such process, or its /proc/" +
                     std::to_string(pid) + "/status has no VmRSS");
  }
  thread_ = std::thread([this] { loop(); });
}

RssSampler::~RssSampler() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void RssSampler::loop() {
  const auto start = Clock::now();
  for (auto next = start; !stop_;) {
    const std::uint64_t rss = readVmRss(pid_);
    {
      std::lock_guard lock(mutex_);
      if (rss == 0) {
        lost_ = true;
        return;
      }
      all_.push_back(rss);
      if (std::chrono::duration<double>(Clock::now() - start).count() >= warmup_) afterWarmup_.push_back(rss);
    }
    next += std::chrono::seconds(1);
    while (!stop_ && Clock::now() < next) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool RssSampler::finish(double maxGrowth) {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  if (lost_) std::fprintf(stderr, "vkrot loadgen: server process %d could not be read any more\n", int(pid_));
  if (afterWarmup_.size() < 2) {
    std::printf("server RSS: %zu samples, %zu after the %s warm-up: too few to judge (run longer)\n",
                all_.size(), afterWarmup_.size(), duration(warmup_).c_str());
    return !lost_;
  }
  const auto [lo, hi] = std::minmax_element(afterWarmup_.begin(), afterWarmup_.end());
  const double change = static_cast<double>(*hi - *lo) / static_cast<double>(*lo);
  const std::uint64_t peak = *std::max_element(all_.begin(), all_.end());
  const bool ok = !lost_ && (maxGrowth <= 0 || change <= maxGrowth);
  std::printf("server RSS after the %s warm-up (%zu samples, 1/s): min %s, max %s, first %s, last %s: "
              "change (max - min) / min %.2f%%%s; peak over the whole run %s\n",
              duration(warmup_).c_str(), afterWarmup_.size(), bytes(*lo).c_str(), bytes(*hi).c_str(),
              bytes(afterWarmup_.front()).c_str(), bytes(afterWarmup_.back()).c_str(), 100 * change,
              maxGrowth > 0 ? (change <= maxGrowth ? printf1(" (within %.1f%%)", 100 * maxGrowth).c_str()
                                                   : printf1(" (MORE than --max-rss-growth %.1f%%)", 100 * maxGrowth).c_str())
                            : "",
              bytes(peak).c_str());
  return ok;
}

namespace {

constexpr std::size_t kOs1Points = 262144;
constexpr double kFramePeriod = 0.1;    // 10 Hz
constexpr double kLatencyTarget = 0.1;  // p99 frame latency target (issue 9, section 4)
// Frames each stream sends on its schedule before the timed ones. The first frames on a new
// connection, and the first after an idle gap, take several times the steady state's time
// (100-225 ms against 10-25 ms measured over a Unix socket: HTTP/2's flow-control window and
// the buffers still growing), which a sensor's long-lived stream pays once.
constexpr unsigned kWarmupFrames = 10;

// One OS1-128 frame: 262,144 points xyz float32 with float32 times over 100 ms, de-skewed
// between two poses.
struct Os1Frame {
  std::vector<glm::vec3> points;
  std::vector<float> times;
  DeskewSpec spec;
};

Os1Frame makeOs1Frame() {
  Os1Frame f;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-50, 50);
  f.points.resize(kOs1Points);
  f.times.resize(kOs1Points);
  for (std::size_t i = 0; i < kOs1Points; ++i) {
    f.points[i] = glm::vec3(u(rng), u(rng), u(rng) / 10);
    f.times[i] = static_cast<float>(kFramePeriod * double(i) / double(kOs1Points));
  }
  f.spec.start = Pose::identity();
  f.spec.end = Pose::fromRotation(ref::fromAxisAngle(glm::dvec3(0, 0, 1), 0.02), glm::dvec3(1.2, 0, 0));
  f.spec.startTime = 0;
  f.spec.endTime = kFramePeriod;
  f.spec.times.values = std::span<const float>(f.times);
  return f;
}

// The first point whose result is beyond loadgen's de-skew bound (as in loadgen.cpp), or "".
std::string checkFrame(const Os1Frame& f, std::span<const glm::vec3> out) {
  const glm::dvec3 dt = f.spec.end.translation - f.spec.start.translation;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::dvec3 p(f.points[i]);
    const double tau = (double(f.times[i]) - f.spec.startTime) / (f.spec.endTime - f.spec.startTime);
    const glm::dvec3 e = interpolate(f.spec.start, f.spec.end, tau).apply(p);
    const double bound = 2 * ((8e-7 + 8.5 * FLT_EPSILON) * glm::length(p) +
                              1.5 * FLT_EPSILON * glm::length(f.spec.start.translation) +
                              2 * FLT_EPSILON * glm::length(dt)) + 1e-6;
    const double err = glm::length(glm::dvec3(out[i]) - e);
    if (!(err <= bound)) return "point " + std::to_string(i) + ": error " + std::to_string(err) + " > bound " + std::to_string(bound);
  }
  return {};
}

struct StreamResult {
  std::vector<double> latency;  // seconds, from each frame's scheduled time to its result
  std::uint64_t errors = 0, mismatches = 0;
  std::string message;
  void fail(const std::string& what) {
    errors++;
    if (message.empty()) message = what;
  }
};

// One sensor's connection: its client, its region (--frame-shared) and its result buffer.
class FrameSender {
 public:
  FrameSender(const LoadgenOptions& o, const Os1Frame& f) : f_(f), c_(o.remote), out_(kOs1Points) {
    if (o.frameShared) {
      // The points, then their times: both by reference, no bytes on the socket.
      region_.emplace(c_.createRegion(kTimesAt + kOs1Points * sizeof(float)));
      rp_ = region_->points(PointLayout::XyzF32, kOs1Points);
      spec_.times.values = region_->times(TimeEncoding::F32Seconds, kOs1Points, kTimesAt);
    }
  }
  // Sends the frame and returns the result.
  std::span<const glm::vec3> send() {
    if (!region_) {
      c_.deskew(f_.spec, f_.points, out_);
      return out_;
    }
    // The sensor's frame lands in the region (copied here: part of the frame's latency).
    auto dst = region_->as<glm::vec3>(kOs1Points);
    auto times = region_->as<float>(kOs1Points, kTimesAt);
    std::copy(f_.points.begin(), f_.points.end(), dst.begin());
    std::copy(f_.times.begin(), f_.times.end(), times.begin());
    c_.deskew(spec_, rp_);
    return dst;
  }

 private:
  static constexpr std::uint64_t kTimesAt = kOs1Points * sizeof(glm::vec3);
  const Os1Frame& f_;
  DeskewSpec spec_ = f_.spec;
  Client c_;
  std::vector<glm::vec3> out_;
  std::optional<Client::SharedRegion> region_;
  RegionPoints rp_;
};

// One stream: a frame every 100 ms from `first` until `end`, frame k scheduled at first + k
// periods whatever the previous ones took (a late frame's latency counts from its schedule).
// The first kWarmupFrames are not timed; of the others, frames 0, 50, 100, ... are checked
// against the reference.
void runStream(FrameSender& sender, const Os1Frame& f, Clock::time_point first, Clock::time_point end,
               StreamResult& r) {
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kFramePeriod));
  std::int64_t k = -std::int64_t(kWarmupFrames);
  for (auto tick = first; tick < end; tick += period, ++k) {
    std::this_thread::sleep_until(tick);
    try {
      const std::span<const glm::vec3> result = sender.send();
      if (k < 0) continue;
      r.latency.push_back(std::chrono::duration<double>(Clock::now() - tick).count());
      if (k % 50 == 0) {
        const std::string bad = checkFrame(f, result);
        if (!bad.empty()) {
          r.mismatches++;
          if (r.message.empty()) r.message = "frame " + std::to_string(k) + ": " + bad;
        }
      }
    } catch (const std::exception& e) {
      r.fail("frame " + std::to_string(k) + ": " + e.what());
    }
  }
}

}  // namespace

int runFrameStreams(const LoadgenOptions& o) {
  if (o.remote.empty()) throw UsageError("loadgen --frame-streams: --remote ADDR is required");
  if (o.frameShared && !o.remote.starts_with("unix:")) {
    throw UsageError("--frame-shared: shared memory needs a unix: --remote address");
  }
  const double seconds = o.duration > 0 ? o.duration : 5;
  const Os1Frame frame = makeOs1Frame();
  std::optional<RssSampler> rss;
  if (o.serverPid > 0) rss.emplace(static_cast<pid_t>(o.serverPid), o.rssWarmup >= 0 ? o.rssWarmup : 0);
  const char* path = o.frameShared ? "shared memory" : (o.remote.starts_with("unix:") ? "Unix socket" : "TCP");
  std::printf("OS1-128 frame streams over %s (%s): one 262,144-point Deskew (4,194,304 B) per stream "
              "every 100 ms, %s per count after %u untimed frames, p99 target %s\n",
              path, o.remote.c_str(), duration(seconds).c_str(), kWarmupFrames, duration(kLatencyTarget).c_str());
  unsigned best = 0;
  bool failed = false;
  for (unsigned n = 1; n <= o.frameStreams; ++n) {
    std::vector<StreamResult> results(n);
    // Each stream first connects and sends one frame, then kWarmupFrames on its schedule, all
    // untimed, as a sensor's long-lived connection would have long before.
    std::vector<std::unique_ptr<FrameSender>> senders(n);
    std::vector<std::thread> threads;
    for (unsigned i = 0; i < n; ++i) {
      threads.emplace_back([&, i] {
        try {
          auto sender = std::make_unique<FrameSender>(o, frame);
          sender->send();
          senders[i] = std::move(sender);
        } catch (const std::exception& e) {
          results[i].fail(std::string("connecting, or the untimed first frame: ") + e.what());
        }
      });
    }
    for (auto& t : threads) t.join();
    threads.clear();
    const auto start = Clock::now() + std::chrono::milliseconds(200);
    const auto end = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(seconds + kWarmupFrames * kFramePeriod));
    for (unsigned i = 0; i < n; ++i) {
      // The streams' frames spread evenly over the period, as independent sensors' would be.
      const auto first = start + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(kFramePeriod * i / n));
      if (senders[i]) threads.emplace_back([&, i, first] { runStream(*senders[i], frame, first, end, results[i]); });
    }
    for (auto& t : threads) t.join();
    double worst = 0, bestP99 = 1e30;
    std::vector<double> every;
    std::uint64_t errors = 0, mismatches = 0;
    for (const StreamResult& r : results) {
      const double p99 = percentile(r.latency, 0.99);
      worst = std::max(worst, p99);
      bestP99 = std::min(bestP99, p99);
      every.insert(every.end(), r.latency.begin(), r.latency.end());
      errors += r.errors;
      mismatches += r.mismatches;
      if (!r.message.empty()) std::fprintf(stderr, "vkrot loadgen: %s\n", r.message.c_str());
    }
    const bool met = errors == 0 && mismatches == 0 && worst <= kLatencyTarget && !every.empty();
    std::printf("  %2u stream(s): %zu frames (%s points/s), frame latency p50 %s, per-stream p99 %s .. %s; "
                "%llu errors, %llu mismatches: %s\n",
                n, every.size(), count(static_cast<std::uint64_t>(double(every.size() * kOs1Points) / seconds)).c_str(),
                duration(percentile(every, 0.5)).c_str(), duration(bestP99).c_str(), duration(worst).c_str(),
                static_cast<unsigned long long>(errors), static_cast<unsigned long long>(mismatches),
                met ? "kept up" : "p99 over 100 ms or failed");
    failed = failed || errors > 0 || mismatches > 0;
    if (!met) break;
    best = n;
  }
  std::printf("vkrot loadgen: largest OS1-128 stream count with per-stream p99 <= 100 ms over %s: %u "
              "(tried up to %u)\n", path, best, o.frameStreams);
  const bool rssOk = !rss || rss->finish(o.maxRssGrowth);
  return !failed && rssOk ? kExitOk : kExitFailure;
}

}  // namespace vkrot::cli
