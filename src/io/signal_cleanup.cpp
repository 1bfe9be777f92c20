#include "io/signal_cleanup.hpp"

#include <sys/random.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstring>
#include <mutex>

namespace vkrot::io::detail {
namespace {

constexpr int kTerminatingSignals[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGTERM, SIGPIPE,
                                       SIGXCPU, SIGXFSZ, SIGALRM, SIGUSR1, SIGUSR2};

enum SlotState : int { kFree, kWriting, kArmed };

struct Slot {
  std::atomic<int> state{kFree};
  char path[PATH_MAX];
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free state");

std::array<Slot, 32> gSlots;

void removeArmedFiles(int sig) {
  const int savedErrno = errno;
  for (Slot& slot : gSlots) {
    if (slot.state.load(std::memory_order_acquire) == kArmed) ::unlink(slot.path);
  }
  // Now the signal's own action: the process ends by it, as it would have without this handler.
  struct sigaction action {};
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  ::sigaction(sig, &action, nullptr);
  ::raise(sig);  // delivered when this handler returns (the signal is blocked while it runs)
  errno = savedErrno;
}

void installHandler() {
  for (const int sig : kTerminatingSignals) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
    struct sigaction action {};
    action.sa_handler = removeArmedFiles;
    sigfillset(&action.sa_mask);  // one cleanup at a time, whatever else arrives
    action.sa_flags = SA_RESTART;
    ::sigaction(sig, &action, nullptr);
  }
}

}  // namespace

void RemoveOnSignal::arm(const std::string& path) {
  disarm();
  static std::once_flag installed;
  std::call_once(installed, installHandler);
  if (path.size() >= PATH_MAX) return;
  for (std::size_t i = 0; i < gSlots.size(); ++i) {
    int expected = kFree;
    if (!gSlots[i].state.compare_exchange_strong(expected, kWriting, std::memory_order_acq_rel)) {
      continue;
    }
    std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
    gSlots[i].state.store(kArmed, std::memory_order_release);
    slot_ = static_cast<int>(i);
    return;
  }
}

void RemoveOnSignal::disarm() {
  if (slot_ < 0) return;
  gSlots[static_cast<std::size_t>(slot_)].state.store(kFree, std::memory_order_release);
  slot_ = -1;
}

std::string randomName(std::size_t length) {
  static constexpr char kChars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
  std::string name(length, 'x');
  unsigned char bytes[64];
  std::size_t got = 0;
  while (got < length && got < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + got, std::min(length, sizeof bytes) - got, GRND_NONBLOCK);
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  // Without the kernel's source (not expected), the clock and the process id: names stay
  // distinct, and O_EXCL still rejects a clash.
  std::uint64_t mix =
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
      (static_cast<std::uint64_t>(::getpid()) << 40);
  for (std::size_t i = 0; i < length; ++i) {
    mix = mix * 6364136223846793005ULL + 1442695040888963407ULL;
    const unsigned v = i < got ? bytes[i] : static_cast<unsigned>(mix >> 33);
    name[i] = kChars[v % (sizeof kChars - 1)];
  }
  return name;
}

}  // namespace vkrot::io::detail
