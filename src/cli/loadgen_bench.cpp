// vkrot loadgen --bench: the service benchmark of BENCHMARKS.md, every ratio from one run:
//   1. 64-point Rotate from 64 concurrent clients vs the Empty RPC on the same server (the
//      median ratio of 7 interleaved pairs of measurements of --bench-seconds / 2 each);
//   2. one OS1-128 frame (262,144 points xyz + float32 time = 4,194,304 B) Deskew round trip
//      over TCP vs a raw TCP echo of the same bytes (an echo server in this process);
//   3. the same frame Deskew in a shared-memory region vs the in-process Engine call.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <utility>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <thread>

#include "commands.hpp"
#include "flags.hpp"
#include "loadgen.hpp"
#include "report.hpp"
#include "vkrot/client.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::cli {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kFramePoints = 262144;

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// Calls of `call` from `clients` threads (a Client each) for `duration`: calls/s and latencies.
struct Rate {
  double callsPerSecond = 0, p50 = 0, p99 = 0;
  std::uint64_t errors = 0;
};
template <class Call>
Rate manyClients(const std::string& address, unsigned clients, double duration, Call call) {
  std::vector<std::vector<double>> lat(clients);
  std::atomic<std::uint64_t> errors{0};
  std::atomic<unsigned> ready{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> threads;
  Clock::time_point start, end;
  for (unsigned i = 0; i < clients; ++i) {
    threads.emplace_back([&, i] {
      Client c(address);
      try {
        call(c);  // connect and warm up
      } catch (...) {
        ++errors;
      }
      ++ready;
      while (!go) std::this_thread::yield();
      while (Clock::now() < end) {
        const auto t0 = Clock::now();
        try {
          call(c);
        } catch (...) {
          ++errors;
        }
        lat[i].push_back(seconds(t0, Clock::now()));
      }
    });
  }
  while (ready < clients) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  start = Clock::now();
  end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(duration));
  go = true;
  for (auto& t : threads) t.join();
  std::vector<double> all;
  for (auto& v : lat) all.insert(all.end(), v.begin(), v.end());
  Rate r;
  r.callsPerSecond = double(all.size()) / seconds(start, Clock::now());
  r.p50 = percentile(all, 0.5);
  r.p99 = percentile(all, 0.99);
  r.errors = errors;
  return r;
}

// Repeats `f` for about `duration` (at least 3 times, after one warm-up): the median seconds.
template <class F>
double repeatMedian(double duration, F f) {
  f();
  std::vector<double> t;
  const auto start = Clock::now();
  while (t.size() < 3 || seconds(start, Clock::now()) < duration) {
    const auto t0 = Clock::now();
    f();
    t.push_back(seconds(t0, Clock::now()));
  }
  return median(t);
}

// A TCP echo server on 127.0.0.1:0 for one connection at a time, in its own thread.
class EchoServer {
 public:
  EchoServer() {
    listen_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (listen_ < 0 || ::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::listen(listen_, 4) != 0 || ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
      throw Error(Error::Kind::Io, std::string("echo server: ") + std::strerror(errno));
    }
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] {
      const int fd = ::accept(listen_, nullptr, nullptr);
      if (fd < 0) return;
      std::vector<char> buf(1 << 16);
      for (;;) {
        const ssize_t n = ::read(fd, buf.data(), buf.size());
        if (n <= 0) break;
        for (ssize_t done = 0; done < n;) {
          const ssize_t w = ::write(fd, buf.data() + done, static_cast<std::size_t>(n - done));
          if (w <= 0) break;
          done += w;
        }
      }
      ::close(fd);
    });
  }
  ~EchoServer() {
    ::shutdown(listen_, SHUT_RDWR);
    ::close(listen_);
    thread_.join();
  }
  int port() const { return port_; }

 private:
  int listen_ = -1;
  int port_ = 0;
  std::thread thread_;
};

// One echo round trip of `bytes` on the connection `fd`: a writer thread sends, this one reads.
void echoRoundTrip(int fd, const std::vector<char>& bytes, std::vector<char>& back) {
  std::thread writer([&] {
    for (std::size_t done = 0; done < bytes.size();) {
      const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (w <= 0) return;
      done += static_cast<std::size_t>(w);
    }
  });
  for (std::size_t got = 0; got < back.size();) {
    const ssize_t n = ::read(fd, back.data() + got, back.size() - got);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  writer.join();
}

struct Frame {
  std::vector<glm::vec3> points;
  std::vector<float> times;
  DeskewSpec spec;
  std::vector<float> tau;
};

Frame makeFrame() {
  Frame f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-50, 50);
  f.points.resize(kFramePoints);
  f.times.resize(kFramePoints);
  f.tau.resize(kFramePoints);
  for (std::size_t i = 0; i < kFramePoints; ++i) {
    f.points[i] = glm::vec3(u(rng), u(rng), u(rng) / 10);
    f.times[i] = 0.1f * float(i) / float(kFramePoints);
    f.tau[i] = static_cast<float>(double(f.times[i]) / 0.1);
  }
  f.spec.start = Pose::identity();
  f.spec.end = Pose::fromRotation(ref::fromAxisAngle(glm::dvec3(0, 0, 1), 0.02), glm::dvec3(1.2, 0, 0));
  f.spec.startTime = 0;
  f.spec.endTime = 0.1;
  f.spec.times.values = std::span<const float>(f.times);
  return f;
}

const char* verdict(double ratio, double target) { return ratio >= target ? "meets" : "BELOW"; }

}  // namespace

int runServiceBench(const LoadgenOptions& o) {
  if (o.remote.empty()) throw UsageError("loadgen --bench: --remote ADDR is required");
  const double d = o.benchSeconds;
  std::uint64_t errors = 0;
  {
    Client c(o.remote);
    const ServiceInfo info = c.info();
    std::printf("server: %s (%s), max message %s, batch delay %llu us\n", info.description.c_str(),
                info.backend.c_str(), bytes(info.maxMessageBytes).c_str(),
                static_cast<unsigned long long>(info.maxBatchDelayUs));
  }

  // 1. 64 clients x 64-point Rotate vs Empty.
  const unsigned clients = o.clients == 4 ? 64 : o.clients;  // --clients other than the default
  std::vector<glm::vec3> in(64, glm::vec3(1, 2, 3));
  const glm::quat q = ref::quatFromWxyz(0.9f, 0.1f, 0.2f, 0.3f);
  // Interleaved pairs: one Empty and one Rotate measurement per round (their order alternating),
  // so that a slow stretch of a shared machine hits both sides of a pair; the figure is the
  // median of the rounds' ratios (each side's figures: the median round's).
  constexpr int kRounds = 7;
  const double slice = std::max(0.25, d / 2);
  std::vector<double> ratios;
  std::vector<std::pair<Rate, Rate>> pairs;
  for (int round = 0; round < kRounds; ++round) {
    const auto measureEmpty = [&] { return manyClients(o.remote, clients, slice, [](Client& c) { c.ping(); }); };
    const auto measureRotate = [&] {
      return manyClients(o.remote, clients, slice, [&](Client& c) {
        std::vector<glm::vec3> out(64);
        c.rotate(q, in, out);
      });
    };
    Rate empty, rotate;
    if (round % 2 == 0) {
      empty = measureEmpty();
      rotate = measureRotate();
    } else {
      rotate = measureRotate();
      empty = measureEmpty();
    }
    errors += empty.errors + rotate.errors;
    ratios.push_back(rotate.callsPerSecond / empty.callsPerSecond);
    pairs.emplace_back(empty, rotate);
  }
  std::vector<std::size_t> order(kRounds);
  for (int i = 0; i < kRounds; ++i) order[std::size_t(i)] = std::size_t(i);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ratios[a] < ratios[b]; });
  const auto& [empty, rotate] = pairs[order[kRounds / 2]];
  const double r1 = ratios[order[kRounds / 2]];
  std::printf("1. %u clients: Empty %.0f calls/s (p50 %s, p99 %s); 64-point Rotate %.0f calls/s "
              "(p50 %s, p99 %s): %.0f%% of Empty, median of %d interleaved pairs of %.2f s "
              "(range %.0f%%-%.0f%%) (target >= 70%%: %s)\n",
              clients, empty.callsPerSecond, duration(empty.p50).c_str(), duration(empty.p99).c_str(),
              rotate.callsPerSecond, duration(rotate.p50).c_str(), duration(rotate.p99).c_str(),
              100 * r1, kRounds, slice, 100 * ratios[order.front()], 100 * ratios[order.back()],
              verdict(r1, 0.7));

  Frame frame = makeFrame();
  std::vector<glm::vec3> out(kFramePoints);
  // The in-process Engine on the same frame: part 3's baseline, and what part 2's compute costs.
  EngineOptions eo;
  eo.backend = parseBackend(o.backend);
  Engine engine(eo);
  const double local = repeatMedian(d, [&] {
    std::copy(frame.points.begin(), frame.points.end(), out.begin());
    // tau from the times, as the server does, inside the timed call.
    for (std::size_t i = 0; i < kFramePoints; ++i) {
      frame.tau[i] = static_cast<float>((double(frame.times[i]) - 0.0) / 0.1);
    }
    engine.transformInterpolated(frame.spec.start, frame.spec.end, frame.tau,
                                 std::span<glm::vec3>(out));
  });
  std::printf("   the frame's Deskew in this process (%s): %s\n", engine.describe().c_str(),
              duration(local).c_str());
  // 2. Deskew over TCP vs a raw TCP echo of the request's bytes.
  // A part that fails (an RPC the server lacks, say) is reported and counted; the others run.
  const auto guarded = [&](const char* part, const auto& f) {
    try {
      f();
    } catch (const std::exception& e) {
      ++errors;
      std::printf("%s failed: %s\n", part, e.what());
    }
  };
  if (!o.tcp.empty()) guarded("2.", [&] {
    Client c(o.tcp);
    const double deskew = repeatMedian(d, [&] { c.deskew(frame.spec, frame.points, out); });
    EchoServer echo;
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(echo.port()));
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      throw Error(Error::Kind::Io, std::string("echo connect: ") + std::strerror(errno));
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    const std::vector<char> bytesOut(kFramePoints * 16, 'x');
    std::vector<char> back(bytesOut.size());
    const double rawEcho = repeatMedian(d, [&] { echoRoundTrip(fd, bytesOut, back); });
    ::shutdown(fd, SHUT_WR);
    ::close(fd);
    const double r2 = rawEcho / deskew;
    std::printf("2. OS1-128 frame (262,144 points, 4,194,304 B) over TCP: Deskew round trip %s, "
                "raw TCP echo of the same bytes %s: %.0f%% of the echo (target >= 50%%: %s)\n",
                duration(deskew).c_str(), duration(rawEcho).c_str(), 100 * r2, verdict(r2, 0.5));
  });
  else {
    std::printf("2. skipped: give --tcp HOST:PORT (the server's TCP address)\n");
  }

  // 3. The frame in a shared-memory region vs the in-process Engine.
  if (o.remote.starts_with("unix:")) guarded("3.", [&] {
    Client c(o.remote);
    // The points and their times in the region, as a sensor driver would leave them: no
    // bytes on the socket. As in the in-process call above, the timed call copies the points
    // in (the frame landing in the output buffer) and reads the times where they lie (written
    // there once, as the in-process call reads frame.times).
    const std::uint64_t timesAt = kFramePoints * sizeof(glm::vec3);
    auto region = c.createRegion(timesAt + kFramePoints * sizeof(float));
    auto p = region.as<glm::vec3>(kFramePoints);
    auto t = region.as<float>(kFramePoints, timesAt);
    const RegionPoints rp = region.points(PointLayout::XyzF32, kFramePoints);
    DeskewSpec spec = frame.spec;
    spec.times.values = region.times(TimeEncoding::F32Seconds, kFramePoints, timesAt);
    std::copy(frame.times.begin(), frame.times.end(), t.begin());
    const double shm = repeatMedian(d, [&] {
      std::copy(frame.points.begin(), frame.points.end(), p.begin());
      c.deskew(spec, rp);
    });
    const double r3 = local / shm;
    std::printf("3. the frame in shared memory: Deskew %s, in-process Engine %s: %.0f%% of "
                "the Engine call (target >= 70%%: %s)\n",
                duration(shm).c_str(), duration(local).c_str(), 100 * r3, verdict(r3, 0.7));
  });
  else {
    std::printf("3. skipped: --remote must be a unix: address for shared memory\n");
  }
  if (errors) std::printf("errors: %llu\n", static_cast<unsigned long long>(errors));
  return errors == 0 ? kExitOk : kExitFailure;
}

}  // namespace vkrot::cli
