// vkrot loadgen: mixed operations and sizes, unary and streaming, from N clients; every
// response is checked against vkrot::ref in double with the engine's documented bounds (with a
// factor 2 of margin, DESIGN.md), so a wrong result is a mismatch and exit 1.
#include "loadgen.hpp"

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "loadgen_rss.hpp"
#include "flags.hpp"
#include "report.hpp"
#include "vkrot/client.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::cli {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kEps = FLT_EPSILON;

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

const std::vector<std::string> kOps = {"rotate",    "axis-angle", "euler",   "per-point",
                                       "slerp",     "slerp-arc",  "compose", "transform",
                                       "deskew",    "shared"};

glm::dvec3 wide(const glm::vec3& v) { return glm::dvec3(v); }
glm::dquat wide(const glm::quat& q) { return glm::dquat(q); }  // glm's component-wise conversion
double dist(const glm::dquat& a, const glm::dquat& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z) + (a.w - b.w) * (a.w - b.w));
}

// One client's generator and checks.
class Worker {
 public:
  Worker(const LoadgenOptions& o, unsigned index, const std::vector<std::string>& ops,
         const std::vector<std::size_t>& sizes)
      : o_(o), ops_(ops), sizes_(sizes), rng_(o.seed * 1000003 + index),
        unary_(o.remote), stream_(streamOptions(o.remote)) {}

  struct Result {
    std::map<std::string, std::vector<double>> latency;  // seconds, per op
    std::uint64_t errors = 0, mismatches = 0, points = 0, streamed = 0;
    std::vector<std::string> messages;
  };

  // Runs calls while `take()` grants one.
  template <class Take>
  Result run(Take take) {
    while (take()) {
      const std::string& op = ops_[pick(ops_.size())];
      const std::size_t n = sizes_[pick(sizes_.size())];
      const bool stream = std::uniform_real_distribution<double>(0, 1)(rng_) < o_.streamFraction;
      rpcSeconds_ = 0;
      try {
        const std::string bad = call(op, n, stream ? stream_ : unary_);
        if (!bad.empty()) {
          ++result_.mismatches;
          note(op + " (" + std::to_string(n) + " points): " + bad);
        }
      } catch (const std::exception& e) {
        ++result_.errors;
        note(op + " (" + std::to_string(n) + " points): " + e.what());
      }
      result_.latency[op].push_back(rpcSeconds_);
      result_.points += n;
      if (stream) ++result_.streamed;
    }
    return std::move(result_);
  }

 private:
  static ClientOptions streamOptions(const std::string& address) {
    ClientOptions c;
    c.address = address;
    c.maxUnaryBytes = 1;        // every point call through the streaming RPC
    c.chunkBytes = 16 << 10;    // several chunks from ~1400 points up
    return c;
  }

  void note(const std::string& m) {
    if (result_.messages.size() < 5) result_.messages.push_back(m);
  }
  std::size_t pick(std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  glm::vec3 point() {
    return glm::vec3(uniform(-100, 100), uniform(-100, 100), uniform(-100, 100));
  }
  glm::quat quat() {
    return ref::quatFromWxyz<float>(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(0.1, 1));
  }
  std::vector<glm::vec3> points(std::size_t n) {
    std::vector<glm::vec3> p(n);
    for (auto& v : p) v = point();
    return p;
  }
  std::vector<glm::quat> quats(std::size_t n) {
    std::vector<glm::quat> q(n);
    for (auto& v : q) v = quat();
    return q;
  }

  // Point i of `out` against `exact` within bound(i); "" or what failed first.
  template <class Exact, class Bound>
  static std::string checkPoints(std::span<const glm::vec3> out, Exact exact, Bound bound) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double err = glm::length(wide(out[i]) - exact(i));
      if (!(err <= bound(i))) {
        return "point " + std::to_string(i) + ": error " + std::to_string(err) + " > bound " +
               std::to_string(bound(i));
      }
    }
    return {};
  }
  template <class Exact>
  static std::string checkQuats(std::span<const glm::quat> out, Exact exact, double bound,
                                bool sign) {
    for (std::size_t i = 0; i < out.size(); ++i) {
      const glm::dquat e = exact(i);
      double err = dist(wide(out[i]), e);
      if (sign) err = std::min(err, dist(wide(out[i]), -e));
      if (!(err <= bound)) {
        return "element " + std::to_string(i) + ": error " + std::to_string(err) + " > " +
               std::to_string(bound);
      }
    }
    return {};
  }

  std::string call(const std::string& op, std::size_t n, Client& c) {
    const auto rotBound = [](const glm::vec3& p) { return 16 * kEps * glm::length(wide(p)) + 1e-30; };
    if (op == "rotate" || op == "axis-angle" || op == "euler") {
      const auto in = points(n);
      std::vector<glm::vec3> out(n);
      glm::dquat q;
      if (op == "rotate") {
        const glm::quat f = quat();
        q = ref::normalize(wide(f));
        timed([&] { c.rotate(f, in, out); });
      } else if (op == "axis-angle") {
        const glm::dvec3 axis(uniform(-1, 1), uniform(-1, 1), uniform(0.1, 1));
        const double angle = uniform(-3, 3);
        q = ref::fromAxisAngle(axis, angle);
        timed([&] { c.rotateAxisAngle(axis, angle, in, out); });
      } else {
        static const char* kSeq[] = {"xyz", "zyx", "zxz", "yzy"};
        Client::Euler e{kSeq[pick(4)], pick(2) == 0, glm::dvec3(uniform(-3, 3), uniform(-1.5, 1.5), uniform(-3, 3))};
        ref::EulerSequence seq;
        ref::parseEulerSequence(e.sequence, e.intrinsic, seq);
        q = Pose::fromEuler(seq, e.angles).rotation;
        timed([&] { c.rotate(Client::Rotation(e), in, out); });
      }
      return checkPoints(out, [&](std::size_t i) { return ref::rotate(q, wide(in[i])); },
                         [&](std::size_t i) { return rotBound(in[i]); });
    }
    if (op == "per-point") {
      const auto in = points(n);
      const auto q = quats(n);
      std::vector<glm::vec3> out(n);
      timed([&] { c.rotate(std::span<const glm::quat>(q), in, out); });
      return checkPoints(out, [&](std::size_t i) { return ref::rotate(wide(q[i]), wide(in[i])); },
                         [&](std::size_t i) { return rotBound(in[i]); });
    }
    if (op == "shared") {
      if (!region_) region_.emplace(c.createRegion(std::max<std::size_t>(1, maxSize()) * 12));
      auto p = region_->as<glm::vec3>(n);
      const auto in = points(n);
      std::copy(in.begin(), in.end(), p.begin());
      const glm::quat f = quat();
      timed([&] { c.rotate(Client::Rotation(wide(f)), region_->points(PointLayout::XyzF32, n)); });
      const glm::dquat q = ref::normalize(wide(f));
      return checkPoints(p, [&](std::size_t i) { return ref::rotate(q, wide(in[i])); },
                         [&](std::size_t i) { return rotBound(in[i]); });
    }
    if (op == "slerp" || op == "slerp-arc") {
      std::vector<float> t(n);
      for (float& v : t) v = static_cast<float>(uniform(-0.5, 1.5));
      std::vector<glm::quat> out(n);
      const auto path = pick(2) == 0 ? SlerpPath::Shortest : SlerpPath::Direct;
      // Angle error <= 4e-7 rad: a chord of about that on the unit sphere, plus the norm error.
      constexpr double kBound = 2 * (4e-7 + 4 * kEps);
      // The reference slerp; on the shortest path with the inputs within 1e-6 of perpendicular,
      // the float and double flip decisions may differ and both arcs are shortest: the one
      // nearer `got` is the reference then (as the kernel tests do).
      const auto expect = [path](const glm::quat& a, const glm::quat& b, float ti, const glm::quat& got) {
        const glm::dquat qa = ref::normalize(wide(a)), qb = ref::normalize(wide(b));
        const glm::dquat e = ref::slerp(qa, qb, double(ti), path);
        if (path != SlerpPath::Shortest || std::abs(glm::dot(qa, qb)) > 1e-6) return e;
        const glm::dquat other = ref::slerp(qa, glm::dot(qa, qb) < 0 ? qb : -qb, double(ti), SlerpPath::Direct);
        return dist(wide(got), other) < dist(wide(got), e) ? other : e;
      };
      if (op == "slerp") {
        const auto q0 = quats(n), q1 = quats(n);
        timed([&] { c.slerp(q0, q1, t, out, path); });
        return checkQuats(out, [&](std::size_t i) { return expect(q0[i], q1[i], t[i], out[i]); }, kBound, false);
      }
      const glm::quat q0 = quat(), q1 = quat();
      timed([&] { c.slerp(q0, q1, t, out, path); });
      return checkQuats(out, [&](std::size_t i) { return expect(q0, q1, t[i], out[i]); }, kBound, false);
    }
    if (op == "compose") {
      const auto a = quats(n), b = quats(n);
      std::vector<glm::quat> out(n);
      timed([&] { c.compose(a, b, out); });
      for (std::size_t i = 0; i < n; ++i) {
        const glm::dquat e = ref::multiply(wide(a[i]), wide(b[i]));
        const double bound = 8 * kEps * ref::norm(wide(a[i])) * ref::norm(wide(b[i]));
        if (!(dist(wide(out[i]), e) <= bound)) return "element " + std::to_string(i) + " off";
      }
      return {};
    }
    if (op == "transform") {
      const auto in = points(n);
      std::vector<glm::vec3> out(n);
      const Pose pose = Pose::fromRotation(wide(quat()), glm::dvec3(uniform(-10, 10), uniform(-10, 10), uniform(-10, 10)));
      std::optional<glm::dvec3> center;
      if (pick(2) == 0) center = glm::dvec3(uniform(-5, 5), uniform(-5, 5), uniform(-5, 5));
      timed([&] { c.transform(pose, in, out, center); });
      const Pose full = center ? Pose{pose.rotation, pose.translation + *center - pose.rotate(*center)} : pose;
      // Around a centre the server shifts by c first: |p - c| and |t'| bound the error.
      return checkPoints(out, [&](std::size_t i) { return full.apply(wide(in[i])); },
                         [&](std::size_t i) {
                           const double r = glm::length(wide(in[i]) - center.value_or(glm::dvec3(0.0)));
                           return 16 * kEps * (r + glm::length(wide(in[i]))) + 4 * kEps * glm::length(full.translation) + 1e-6;
                         });
    }
    if (op == "deskew") {
      const auto in = points(n);
      std::vector<glm::vec3> out(n);
      std::vector<float> times(n);
      for (float& t : times) t = static_cast<float>(uniform(0, 0.1));
      DeskewSpec spec;
      spec.start = Pose::fromRotation(wide(quat()), glm::dvec3(uniform(-2, 2), 0, 0));
      const glm::dquat step = ref::fromAxisAngle(glm::dvec3(0, 0, 1), uniform(-0.3, 0.3));
      spec.end = Pose::fromRotation(ref::multiply(step, spec.start.rotation), glm::dvec3(uniform(-2, 2), 1, 0));
      spec.startTime = 0;
      spec.endTime = 0.1;
      spec.times.values = std::span<const float>(times);
      timed([&] { c.deskew(spec, in, out); });
      const glm::dvec3 dt = spec.end.translation - spec.start.translation;
      return checkPoints(out,
                         [&](std::size_t i) {
                           const double tau = (double(times[i]) - spec.startTime) / (spec.endTime - spec.startTime);
                           return interpolate(spec.start, spec.end, tau).apply(wide(in[i]));
                         },
                         [&](std::size_t i) {
                           return 2 * ((8e-7 + 8.5 * kEps) * glm::length(wide(in[i])) +
                                       1.5 * kEps * glm::length(spec.start.translation) +
                                       2 * kEps * glm::length(dt)) + 1e-6;
                         });
    }
    throw UsageError("--ops: unknown operation '" + op + "'");
  }

  // Runs one RPC, adding its time (only the call's: not making the inputs or checking the
  // results) to the current call's latency.
  template <class F>
  void timed(const F& f) {
    const auto t0 = Clock::now();
    f();
    rpcSeconds_ += std::chrono::duration<double>(Clock::now() - t0).count();
  }

  std::size_t maxSize() const { return *std::max_element(sizes_.begin(), sizes_.end()); }

  const LoadgenOptions& o_;
  const std::vector<std::string>& ops_;
  const std::vector<std::size_t>& sizes_;
  std::mt19937_64 rng_;
  Client unary_, stream_;
  std::optional<Client::SharedRegion> region_;
  Result result_;
  double rpcSeconds_ = 0;
};

}  // namespace

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

int runLoadgen(const LoadgenOptions& o) {
  // As the server does (src/service/server.cpp): freed frame-sized buffers stay in the process
  // for the next call rather than go back to the kernel and be page-faulted in again.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  if (o.bench) return runServiceBench(o);
  if (o.frameStreams > 0) return runFrameStreams(o);
  if (o.remote.empty()) throw UsageError("loadgen: --remote ADDR is required");
  if (o.clients == 0) throw UsageError("--clients: at least 1");
  std::vector<std::string> ops = splitList(o.ops);
  if (o.shared && std::find(ops.begin(), ops.end(), "shared") == ops.end()) ops.push_back("shared");
  if (ops.empty()) throw UsageError("--ops: no operation given");
  for (const std::string& op : ops) {
    if (std::find(kOps.begin(), kOps.end(), op) == kOps.end()) {
      throw UsageError("--ops: unknown operation '" + op + "'; the operations are rotate, "
                       "axis-angle, euler, per-point, slerp, slerp-arc, compose, transform, "
                       "deskew, shared");
    }
  }
  std::vector<std::size_t> sizes;
  for (const std::string& s : splitList(o.sizes)) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (*end != '\0' || v == 0 || v > (1ull << 26)) {
      throw UsageError("--sizes: '" + s + "' is not a size from 1 to 67108864 points");
    }
    sizes.push_back(static_cast<std::size_t>(v));
  }
  if (sizes.empty()) throw UsageError("--sizes: no size given");
  const std::uint64_t calls = o.calls == 0 && o.duration <= 0 ? 1000 : o.calls;

  std::optional<RssSampler> rss;
  if (o.serverPid > 0) {
    const double warmup = o.rssWarmup >= 0 ? o.rssWarmup : (o.duration > 0 ? std::min(60.0, o.duration / 5) : 10.0);
    rss.emplace(static_cast<pid_t>(o.serverPid), warmup);
  }
  std::atomic<std::uint64_t> granted{0};
  const auto start = Clock::now();
  const auto deadline = o.duration > 0 ? start + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(o.duration))
                                       : Clock::time_point::max();
  const auto take = [&] {
    if (Clock::now() >= deadline) return false;
    return calls == 0 || granted.fetch_add(1) < calls;
  };
  std::vector<Worker::Result> results(o.clients);
  std::vector<std::thread> threads;
  for (unsigned i = 0; i < o.clients; ++i) {
    threads.emplace_back([&, i] {
      try {
        Worker w(o, i, ops, sizes);
        results[i] = w.run(take);
      } catch (const std::exception& e) {
        results[i].errors++;
        results[i].messages.push_back(e.what());
      }
    });
  }
  for (auto& t : threads) t.join();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();

  Worker::Result all;
  for (auto& r : results) {
    for (auto& [op, v] : r.latency) all.latency[op].insert(all.latency[op].end(), v.begin(), v.end());
    all.errors += r.errors;
    all.mismatches += r.mismatches;
    all.points += r.points;
    all.streamed += r.streamed;
    for (auto& m : r.messages) {
      if (all.messages.size() < 10) all.messages.push_back(m);
    }
  }
  std::vector<double> every;
  for (auto& [op, v] : all.latency) every.insert(every.end(), v.begin(), v.end());
  const std::size_t n = every.size();
  if (!o.quiet) {
    for (auto& [op, v] : all.latency) {
      std::printf("  %-11s %8zu calls  p50 %9s  p99 %9s\n", op.c_str(), v.size(),
                  duration(percentile(v, 0.5)).c_str(), duration(percentile(v, 0.99)).c_str());
    }
  }
  for (const std::string& m : all.messages) std::fprintf(stderr, "vkrot loadgen: %s\n", m.c_str());
  std::printf(
      "vkrot loadgen: %u clients, %zu calls (%llu streamed) in %s: %.0f calls/s, %s points/s; "
      "latency p50 %s, p99 %s; %llu errors, %llu mismatches\n",
      o.clients, n, static_cast<unsigned long long>(all.streamed), duration(seconds).c_str(),
      static_cast<double>(n) / seconds,
      count(static_cast<std::uint64_t>(static_cast<double>(all.points) / seconds)).c_str(),
      duration(percentile(every, 0.5)).c_str(), duration(percentile(every, 0.99)).c_str(),
      static_cast<unsigned long long>(all.errors), static_cast<unsigned long long>(all.mismatches));
  const bool rssOk = !rss || rss->finish(o.maxRssGrowth);
  return all.errors == 0 && all.mismatches == 0 && rssOk ? kExitOk : kExitFailure;
}

}  // namespace vkrot::cli
