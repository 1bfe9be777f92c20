// `vkrot serve` as a child process for the service tests: started with given flags on a fresh
// Unix socket in a temporary directory and/or 127.0.0.1:0 with --log-format json, the JSON start
// line parsed for the bound addresses, stopped with SIGTERM (its exit code returned), killed
// after a bounded time.
#pragma once

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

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

}  // namespace vkrot::test
