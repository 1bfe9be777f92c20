// All-or-nothing output, as a ByteSink: what the point-cloud writers stream into (vkrot_pointcloud)
// and what the vkrot tool's text output goes to (src/cli).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/byte_stream.hpp"

namespace vkrot::io {

// Output that appears complete or not at all. To a file: written to a temporary file in the
// target's directory (".NAME.tmp-XXXXXX", with the target's mode) and renamed over the target by
// commit(); if commit() is never reached, the destructor removes the temporary file and the
// target is untouched. A target that exists and is not a regular file (a terminal, /dev/null, a
// pipe) is written directly. Standard output ("-" or empty: isStdStream) streams: bytes go out as
// they are handed over, unbuffered (callers buffer), so after an error some output may already
// have been written (startedStreaming() says so); a caller that must write all or nothing there
// creates the OutputFile only once everything has been computed.
// Errors throw Error(Kind::Io) naming the file and the OS reason.
class OutputFile final : public ByteSink {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile() override;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(const std::byte* data, std::size_t size) override;
  // Closes and (for a file) renames the temporary file over the target.
  void commit();

  // "<stdout>" or the path as given.
  const std::string& name() const { return name_; }
  std::uint64_t bytesWritten() const { return written_; }
  // Whether bytes already went somewhere they cannot be taken back from (stdout, a pipe).
  bool startedStreaming() const { return temp_.empty() && written_ > 0; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);

  std::string name_;
  std::string target_;  // file to rename over; empty when writing in place
  std::string temp_;    // temporary file, while it exists
  int fd_ = -1;
  bool ownsFd_ = false;
  std::uint64_t written_ = 0;
};

}  // namespace vkrot::io
