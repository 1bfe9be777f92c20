// Internal: an unnamed temporary file, for data that must wait until the end of its input (the
// points of XYZ text written as PLY, whose header needs the point count first).
#pragma once

#include <string>

namespace vkrot::io::detail {

// A temporary file with no name: made with O_TMPFILE where the file system supports it, else
// with mkstemp and unlinked at once, so nothing is left behind, not even after a crash. Read and
// write it through FileSink / FileSource on fd(). Errors throw Error(Kind::Io) naming the
// directory and the OS reason.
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

}  // namespace vkrot::io::detail
