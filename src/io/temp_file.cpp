#include "io/temp_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "vkrot/error.hpp"

namespace vkrot::io::detail {
namespace {

// A descriptor of an unnamed file in `dir`, or -1 with errno set.
int openUnnamed(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd >= 0) return fd;
  // O_TMPFILE unsupported by the kernel or the file system: a named file, unlinked at once.
  if (errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL) return -1;
  std::string path = dir + "/.vkrot-spool-XXXXXX";
  const int named = ::mkostemp(path.data(), O_CLOEXEC);
  if (named < 0) return -1;
  ::unlink(path.c_str());
  return named;
}

}  // namespace

TempFile::TempFile(const std::string& directory) {
  std::string dir = directory;
  if (dir.empty()) {
    const char* tmpdir = std::getenv("TMPDIR");
    dir = tmpdir && *tmpdir ? tmpdir : "/tmp";
    fd_ = openUnnamed(dir);
    if (fd_ < 0 && dir != "/tmp") {
      dir = "/tmp";
      fd_ = openUnnamed(dir);
    }
  } else {
    fd_ = openUnnamed(dir);
  }
  name_ = "a temporary file in " + dir;
  if (fd_ < 0) {
    throw Error(Error::Kind::Io, "cannot create " + name_ + ": " + std::strerror(errno));
  }
}

TempFile::~TempFile() {
  if (fd_ >= 0) ::close(fd_);
}

void TempFile::rewind() {
  if (::lseek(fd_, 0, SEEK_SET) != 0) {
    throw Error(Error::Kind::Io, "cannot read back " + name_ + ": " + std::strerror(errno));
  }
}

}  // namespace vkrot::io::detail
