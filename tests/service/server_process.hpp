// `vkrot serve` as a child process for the service tests: started with given flags on a fresh
// Unix socket in a temporary directory and/or 127.0.0.1:0 with --log-format json, the JSON start
// line parsed for the bound addresses, stopped with SIGTERM (its exit code returned), killed
// after a bounded time.
#pragma once

#include <signal.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fault/child_process.hpp"
#include "support/temp_dir.hpp"

#ifndef VKROT_CLI_PATH
#error "VKROT_CLI_PATH: the path of the vkrot tool"
#endif

namespace vkrot::test {

struct ServerOptions {
  std::vector<std::string> flags;  // after `serve`, e.g. {"--backend", "vulkan"}
  bool unixSocket = true;          // --listen unix:<temp>/vkrot.sock
  bool tcp = true;                 // --listen 127.0.0.1:0
  bool json = true;                // --log-format json (the start line is parsed only then)
  std::map<std::string, std::string> env;
  std::chrono::milliseconds startLimit{30000};
};

// A process's resident memory from /proc/<pid>/status: VmRSS now and VmHWM, its peak.
struct MemoryStatus {
  std::uint64_t rssBytes = 0;  // VmRSS
  std::uint64_t hwmBytes = 0;  // VmHWM: the most resident at once since the process began
  bool valid = false;          // false when the process is gone
};
inline MemoryStatus readMemoryStatus(pid_t pid) {
  MemoryStatus m;
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    const auto field = [&](const char* key, std::uint64_t& out) {
      if (line.rfind(key, 0) != 0) return;
      out = std::strtoull(line.c_str() + std::string(key).size(), nullptr, 10) * 1024;  // kB
      m.valid = true;
    };
    field("VmRSS:", m.rssBytes);
    field("VmHWM:", m.hwmBytes);
  }
  return m;
}

// The documented bound on vkrot serve's resident memory (README, "Memory"), for its flags:
//   base + 1.5 Q + S + W * T + M * 2 * min(4 F + 1 MiB, largest message)
// Q = --max-queue-bytes: admitted requests each hold their request and response (the ticket of
//     2 x request size), plus the serialized response in gRPC's send buffer (up to half again);
// S = the engine's staging (EngineOptions::maxStagingBytes, 256 MiB; 0 for the CPU backends);
// W = --workers threads, T = 256 KiB each of touched stack and per-thread malloc state;
// M = messages received but not yet admitted at once, each held raw and parsed, each up to
//     gRPC's limit of 4 F + 1 MiB (F = --max-message-bytes), or the callers' largest message
//     when that is smaller: in a test, the concurrent callers;
//     Under --max-pending-bytes P (a hard cap on them, PendingGate) the term is P instead;
// base = the idle server: code, gRPC, the device and its pipelines (lavapipe: ~kBase).
// Shared-memory regions are the client's memory, mapped and counted only where touched; a
// region-heavy test adds its regions' bytes.
struct MemoryBound {
  static constexpr std::uint64_t kMiB = std::uint64_t(1) << 20;
  static constexpr std::uint64_t kBase = 160 * kMiB;
  std::uint64_t maxQueueBytes = 256 * kMiB;
  std::uint64_t maxMessageBytes = 16 * kMiB;
  std::uint64_t stagingBytes = 256 * kMiB;
  unsigned workers = 64;
  unsigned messagesInFlight = 1;
  std::uint64_t largestMessage = 0;  // what the callers send at most (0: gRPC's limit)
  std::uint64_t regionBytes = 0;
  std::uint64_t maxPendingBytes = 0;  // --max-pending-bytes (0: none, M messages counted)

  // The bound for the flags of `serve` in `flags` (those not given keep their defaults).
  // `messagesInFlight` callers sending messages of at most `largestMessage` bytes (0: any size).
  static MemoryBound forFlags(const std::vector<std::string>& flags, unsigned messagesInFlight = 1,
                              std::uint64_t largestMessage = 0) {
    MemoryBound b;
    b.messagesInFlight = messagesInFlight;
    b.largestMessage = largestMessage;
    for (std::size_t i = 0; i + 1 < flags.size(); ++i) {
      const std::string& f = flags[i];
      const std::string& v = flags[i + 1];
      if (f == "--max-queue-bytes") b.maxQueueBytes = std::stoull(v);
      if (f == "--max-message-bytes") b.maxMessageBytes = std::stoull(v);
      if (f == "--workers") b.workers = unsigned(std::stoul(v));
      if (f == "--max-pending-bytes") b.maxPendingBytes = std::stoull(v);
      if (f == "--backend" && (v == "cpu" || v == "cpu-fast")) b.stagingBytes = 0;
    }
    return b;
  }
  // One message as received: gRPC's limit, or less when the callers' largest is known.
  std::uint64_t messageBytes() const {
    const std::uint64_t limit = 4 * maxMessageBytes + kMiB;
    return largestMessage != 0 && largestMessage < limit ? largestMessage : limit;
  }
  std::uint64_t bytes() const {
    return kBase + maxQueueBytes + maxQueueBytes / 2 + stagingBytes + workers * (256 * 1024) +
           pendingTerm() + regionBytes;
  }
  // Messages not yet admitted: the cap, or M messages raw and parsed.
  std::uint64_t pendingTerm() const {
    return maxPendingBytes != 0 ? maxPendingBytes : messagesInFlight * 2 * messageBytes();
  }
  std::string describe() const {
    return std::to_string(bytes() / kMiB) + " MiB (base " + std::to_string(kBase / kMiB) +
           " MiB, queue " + std::to_string(maxQueueBytes / kMiB) + " MiB x 1.5, staging " +
           std::to_string(stagingBytes / kMiB) + " MiB, " + std::to_string(workers) + " workers, " +
           (maxPendingBytes != 0
                ? "--max-pending-bytes " + std::to_string(maxPendingBytes / kMiB) + " MiB)"
                : std::to_string(messagesInFlight) + " message(s) of up to " +
                      std::to_string((messageBytes() + kMiB - 1) / kMiB) + " MiB in flight)");
  }
};

// The start line's "listen" array.
inline std::vector<std::string> listenAddresses(const std::string& startLine) {
  std::vector<std::string> out;
  const std::size_t key = startLine.find("\"listen\":[");
  if (key == std::string::npos) return out;
  std::size_t pos = key + 10;
  const std::size_t end = startLine.find(']', pos);
  while (pos < end) {
    const std::size_t open = startLine.find('"', pos);
    if (open == std::string::npos || open > end) break;
    const std::size_t close = startLine.find('"', open + 1);
    out.push_back(startLine.substr(open + 1, close - open - 1));
    pos = close + 1;
  }
  return out;
}

class ServerProcess {
 public:
  explicit ServerProcess(const ServerOptions& o = {}) : dir_("vkrot-serve") {
    ChildOptions c;
    c.argv = {VKROT_CLI_PATH, "serve"};
    if (o.unixSocket) {
      c.argv.push_back("--listen");
      c.argv.push_back("unix:" + (dir_.dir() / "vkrot.sock").string());
    }
    if (o.tcp) {
      c.argv.push_back("--listen");
      c.argv.push_back("127.0.0.1:0");
    }
    if (o.json) {
      c.argv.push_back("--log-format");
      c.argv.push_back("json");
    }
    c.argv.insert(c.argv.end(), o.flags.begin(), o.flags.end());
    c.setEnv = o.env;
    c.setEnv["VKROT_CACHE_DIR"] = (dir_.dir() / "cache").string();
    c.captureDir = dir_.dir();
    child_ = std::make_unique<Child>(c);
    const auto deadline = std::chrono::steady_clock::now() + o.startLimit;
    for (;;) {
      const std::string err = stderrText();
      const std::size_t at = err.find("{\"event\":\"start\"");
      if (at != std::string::npos && err.find('\n', at) != std::string::npos) {
        startLine_ = err.substr(at, err.find('\n', at) - at);
        break;
      }
      if (!child_->running()) {
        outcome_ = child_->wait();
        started_ = false;
        return;
      }
      if (std::chrono::steady_clock::now() > deadline) {
        outcome_ = child_->wait(std::chrono::milliseconds(0));
        throw std::runtime_error("vkrot serve did not start in time: " + stderrText());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    started_ = true;
    for (const std::string& a : listenAddresses(startLine_)) {
      if (a.starts_with("unix:")) unix_ = a;
      else tcp_ = a;
    }
  }
  ~ServerProcess() {
    if (started_ && child_->running()) stop(std::chrono::seconds(5));
  }

  // Whether the start line came (else the child ended: outcome()).
  bool started() const { return started_; }
  const std::string& startLine() const { return startLine_; }
  const std::string& unixAddress() const { return unix_; }  // "unix:/tmp/..."
  const std::string& tcpAddress() const { return tcp_; }    // "127.0.0.1:port"
  pid_t pid() const { return child_->pid(); }
  const std::filesystem::path& dir() const { return dir_.dir(); }
  std::string stderrText() const { return readWholeFile(dir_.dir() / "stderr"); }
  bool running() { return child_->running(); }
  // The child's VmRSS and VmHWM now (valid false once it has ended).
  MemoryStatus memory() const { return readMemoryStatus(child_->pid()); }

  // Sends `sig` and waits up to `limit` for the end (killed after it: outcome().timedOut).
  const Outcome& stop(std::chrono::milliseconds limit = std::chrono::seconds(20), int sig = SIGTERM) {
    if (child_->running()) ::kill(child_->pid(), sig);
    outcome_ = child_->wait(limit);
    started_ = false;
    return outcome_;
  }
  // Waits for the child to end by itself, up to `limit`.
  const Outcome& waitExit(std::chrono::milliseconds limit) {
    outcome_ = child_->wait(limit);
    started_ = false;
    return outcome_;
  }
  const Outcome& outcome() const { return outcome_; }

 private:
  TempDir dir_;
  std::unique_ptr<Child> child_;
  bool started_ = false;
  std::string startLine_, unix_, tcp_;
  Outcome outcome_;
};

// One server for a whole test suite: the fixture's SetUpTestSuite starts it, its
// TearDownTestSuite stops it, expecting exit 0 (the drain's promise), and deletes it.
inline void startSuiteServer(ServerProcess*& server, const ServerOptions& o) {
  server = new ServerProcess(o);
  ASSERT_TRUE(server->started()) << server->outcome().err;
}
inline void stopSuiteServer(ServerProcess*& server) {
  const Outcome& o = server->stop();
  EXPECT_TRUE(o.exited && o.code == 0) << o.describe() << "\n" << o.err;
  delete server;
  server = nullptr;
}

}  // namespace vkrot::test
