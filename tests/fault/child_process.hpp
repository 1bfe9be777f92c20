// The vkrot tool (or any program) run as a child process for the fault tests: a chosen
// environment (LD_PRELOAD of the fault shim included, behind the sanitizer runtime when this
// test runs under one), stdout and stderr captured in files, stdin from a file or a pipe the
// test feeds, a time limit, and how it ended (an exit code or a signal).
#pragma once

#include <fcntl.h>
#include <link.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace vkrot::test {

inline std::string readWholeFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeWholeFile(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

// The path of the AddressSanitizer runtime this process runs with, "" when none: a child built
// the same way must preload it before any other library (ASan insists on coming first).
inline std::string sanitizerRuntime() {
  std::string found;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* data) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("/libasan.so") != std::string::npos) {
          *static_cast<std::string*>(data) = name;
          return 1;
        }
        return 0;
      },
      &found);
  return found;
}

// LD_PRELOAD for a child that loads `library`: behind the sanitizer runtime where there is one.
inline std::string preloadValue(const std::string& library) {
  const std::string runtime = sanitizerRuntime();
  return runtime.empty() ? library : runtime + ":" + library;
}

// How a child ended.
struct Outcome {
  bool exited = false;  // exit code in `code`
  int code = -1;
  int signal = 0;  // the signal that ended it, when !exited
  bool timedOut = false;
  std::string out, err;
  // "exit 3", "signal 15", "timeout": for messages.
  std::string describe() const {
    if (timedOut) return "timeout";
    return exited ? "exit " + std::to_string(code) : "signal " + std::to_string(signal);
  }
};

struct ChildOptions {
  std::vector<std::string> argv;              // argv[0] is the program's path
  std::map<std::string, std::string> setEnv;  // added to (or replacing in) this environment
  std::vector<std::string> unsetEnv;
  std::optional<std::filesystem::path> stdinFile;  // else a pipe (feed()) or /dev/null
  bool stdinPipe = false;
  std::filesystem::path captureDir;  // gets "stdout" and "stderr"
};

// A started child. Its destructor kills it if it still runs.
class Child {
 public:
  explicit Child(const ChildOptions& o) : capture_(o.captureDir) {
    std::vector<std::string> env;
    for (char** e = environ; *e; ++e) {
      const std::string entry = *e;
      const std::string name = entry.substr(0, entry.find('='));
      bool drop = o.setEnv.count(name) > 0;
      for (const std::string& u : o.unsetEnv) drop = drop || u == name;
      if (!drop) env.push_back(entry);
    }
    for (const auto& [name, value] : o.setEnv) env.push_back(name + "=" + value);
    std::vector<char*> envp, argv;
    for (std::string& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::vector<std::string> args = o.argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const std::string outPath = (capture_ / "stdout").string();
    const std::string errPath = (capture_ / "stderr").string();
    const std::string inPath = o.stdinFile ? o.stdinFile->string() : "/dev/null";
    int fds[2] = {-1, -1};
    if (o.stdinPipe && ::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");

    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int in = o.stdinPipe ? fds[0] : ::open(inPath.c_str(), O_RDONLY);
      const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in < 0 || out < 0 || err < 0) ::_exit(126);
      ::dup2(in, 0);
      ::dup2(out, 1);
      ::dup2(err, 2);
      // Default signal actions and no blocked signals, whatever the test runner set.
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGQUIT}) ::signal(sig, SIG_DFL);
      ::execve(argv[0], argv.data(), envp.data());
      ::_exit(127);
    }
    if (o.stdinPipe) {
      ::close(fds[0]);
      stdin_ = fds[1];
    }
  }
  ~Child() {
    closeStdin();
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }

  // Writes to the child's stdin pipe; false when the child closed it (or ended).
  bool feed(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(stdin_, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  void closeStdin() {
    if (stdin_ >= 0) ::close(stdin_);
    stdin_ = -1;
  }

  // Whether it is still running (not reaped).
  bool running() {
    if (reaped_) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      reaped_ = true;
      status_ = status;
      return false;
    }
    return true;
  }

  // Waits up to `limit` (then kills it: timedOut) and collects what it wrote.
  Outcome wait(std::chrono::milliseconds limit = std::chrono::seconds(30)) {
    Outcome r;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (running()) {
      if (std::chrono::steady_clock::now() > deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status_, 0);
        reaped_ = true;
        r.timedOut = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    closeStdin();
    r.exited = WIFEXITED(status_);
    r.code = r.exited ? WEXITSTATUS(status_) : -1;
    r.signal = WIFSIGNALED(status_) ? WTERMSIG(status_) : 0;
    r.out = readWholeFile(capture_ / "stdout");
    r.err = readWholeFile(capture_ / "stderr");
    return r;
  }

 private:
  std::filesystem::path capture_;
  pid_t pid_ = -1;
  int stdin_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

// Runs a child to its end.
inline Outcome runChild(const ChildOptions& o,
                        std::chrono::milliseconds limit = std::chrono::seconds(30)) {
  Child child(o);
  return child.wait(limit);
}

}  // namespace vkrot::test
