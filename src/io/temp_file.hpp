// Internal: temporary files. An unnamed one for data that must wait until the end of its input
// (the points of XYZ text written as PLY, whose header needs the point count first), and the
// named ones that io::OutputFile falls back to where a file system has no O_TMPFILE.
#pragma once

#include <string>

#include "io/signal_cleanup.hpp"

namespace vkrot::io::detail {

// A temporary file with no name: made with O_TMPFILE where the file system supports it, else
// created under an unpredictable name and unlinked at once (removed by a terminating signal in
// between: RemoveOnSignal), so nothing is left behind, not even after a crash. Read and write it
// through FileSink / FileSource on fd(). Errors throw Error(Kind::Io) naming the directory and
// the OS reason.
class TempFile {
 public:
  // In `directory`; when empty, in $TMPDIR, or /tmp when $TMPDIR is unset, empty or unusable.
  explicit TempFile(const std::string& directory = {});
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  int fd() const { return fd_; }
  // "a temporary file in DIR", for messages.
  const std::string& name() const { return name_; }
  // Moves the file position back to the start, to read what was written.
  void rewind();

 private:
  int fd_ = -1;
  std::string name_;
};

// Whether open(2) failing with `err` for O_TMPFILE means the kernel or the file system does not
// support it (then a named file is the way), rather than a real error.
bool tmpfileUnsupported(int err);

// open(2) retried while it fails with EINTR; -1 with errno set on failure.
int openRetrying(const char* path, int flags, unsigned mode = 0);

// Creates a new file `prefix` + 6 random characters (`prefix` includes the directory) with
// O_CREAT | O_EXCL | O_CLOEXEC | `flags` and mode 0600, `guard` protecting its name from before
// it exists, so that no signal can leave it behind. Returns the descriptor and sets `path`, or
// returns -1 with errno set (guard disarmed).
int createNamed(const std::string& prefix, int flags, RemoveOnSignal& guard, std::string& path);

}  // namespace vkrot::io::detail
