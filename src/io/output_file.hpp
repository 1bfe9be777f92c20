// All-or-nothing output, as a ByteSink: what the point-cloud writers stream into (vkrot_pointcloud)
// and what the vkrot tool's text output goes to (src/cli).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/byte_stream.hpp"
#include "io/signal_cleanup.hpp"

namespace vkrot::io {

// Output that appears complete or not at all. To a file: written to an unnamed file in the
// target's directory (O_TMPFILE), which commit() flushes to disk (fsync) and links in place of
// the target; until then nothing is visible, and nothing is left if the process ends early, even
// by SIGKILL (an existing target is replaced through a temporary name, linked and at once
// renamed: a SIGKILL in that instant leaves that name; other signals remove it). Where the file system has no O_TMPFILE, to a named temporary file beside the
// target (".NAME.tmp-XXXXXX"), renamed over it by commit() and removed by the destructor, or by
// a terminating signal (detail::RemoveOnSignal). Either way the file gets the target's mode (or
// what a plain open would give), an existing target is replaced at once (rename) and is
// untouched if commit() is never reached, and a symbolic link is followed (what it points to is
// replaced). A target that exists and is not a regular file (a terminal, /dev/null, a pipe) is
// written directly. Standard output ("-" or empty: isStdStream) streams: bytes go out as they
// are handed over, unbuffered (callers buffer), so after an error some output may already have
// been written (startedStreaming() says so); a caller that must write all or nothing there
// creates the OutputFile only once everything has been computed.
// System calls interrupted by a signal (EINTR) are retried. Errors throw Error(Kind::Io) naming
// the file and the OS reason.
class OutputFile final : public ByteSink {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile() override;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const std::byte* data, std::size_t size) override;
  // Makes the file the target: flushes it to disk, links or renames it into place, closes it.
  void commit();

  // "<stdout>" or the path as given.
  const std::string& name() const { return name_; }
  std::uint64_t bytesWritten() const { return written_; }
  // Whether bytes already went somewhere they cannot be taken back from (stdout, a pipe).
  bool startedStreaming() const { return !replacing_ && written_ > 0; }
  // Whether the output is an unnamed (O_TMPFILE) file until commit(), for tests.
  bool unnamed() const { return unnamed_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);
  void openNamedTemp(const std::string& dir, const std::string& base);
  void linkUnnamed();

  std::string name_;
  std::string target_;  // the file to create or replace; empty when writing in place
  std::string dir_;     // target_'s directory and file name
  std::string base_;
  bool replacing_ = false;  // a temporary file becomes target_ on commit()
  bool committed_ = false;  // commit() succeeded
  bool targetExisted_ = false;  // at construction
  bool unnamed_ = false;        // the temporary file is an O_TMPFILE one
  std::string temp_;            // the named temporary file, while it exists
  detail::RemoveOnSignal tempGuard_;
  int fd_ = -1;
  bool ownsFd_ = false;
  std::uint64_t written_ = 0;
};

}  // namespace vkrot::io
