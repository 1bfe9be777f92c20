// Internal: files to remove if a signal ends the process before they are renamed into place
// (the named temporary files of io::OutputFile and io::detail::TempFile where the file system
// has no O_TMPFILE), and the unpredictable names those files get.
#pragma once

#include <string>

namespace vkrot::io::detail {

// While it lives, `path` is removed if the process receives a signal whose action is to end it
// (SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGPIPE, SIGXCPU, SIGXFSZ, SIGALRM, SIGUSR1, SIGUSR2); the
// signal then takes its default action (the process ends as it would have, with that signal).
// The first instance installs the handler, for each of those signals whose action is still the
// default one: a signal the program ignores or handles itself is left alone. The handler is
// async-signal-safe: it reads a fixed table of paths (32 entries; beyond that a path is not
// protected) and calls only unlink, sigaction and raise.
class RemoveOnSignal {
 public:
  RemoveOnSignal() = default;
  explicit RemoveOnSignal(const std::string& path) { arm(path); }
  ~RemoveOnSignal() { disarm(); }
  RemoveOnSignal(const RemoveOnSignal&) = delete;
  RemoveOnSignal& operator=(const RemoveOnSignal&) = delete;

  // Protects `path` (replacing any path this object protected before).
  void arm(const std::string& path);
  // Stops protecting it (the file was renamed, linked or removed).
  void disarm();

 private:
  int slot_ = -1;
};

// `length` characters from [A-Za-z0-9], from the kernel's random source (for temporary names
// that others cannot predict, as mkstemp's).
std::string randomName(std::size_t length);

}  // namespace vkrot::io::detail
