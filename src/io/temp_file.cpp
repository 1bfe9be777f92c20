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
  const int fd = openRetrying(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd >= 0 || !tmpfileUnsupported(errno)) return fd;
  // No O_TMPFILE here: a named file, unlinked at once.
  RemoveOnSignal guard;
  std::string path;
  const int named = createNamed(dir + "/.vkrot-spool-", O_RDWR, guard, path);
  if (named >= 0) ::unlink(path.c_str());
  return named;
}

}  // namespace

bool tmpfileUnsupported(int err) {
  // EOPNOTSUPP: the file system; EISDIR: a kernel older than 3.11, which takes O_TMPFILE's
  // O_DIRECTORY part alone; EINVAL: flags this kernel does not know.
  return err == EOPNOTSUPP || err == EISDIR || err == EINVAL;
}

int openRetrying(const char* path, int flags, unsigned mode) {
  for (;;) {
    const int fd = ::open(path, flags, static_cast<mode_t>(mode));
    if (fd >= 0 || errno != EINTR) return fd;
  }
}

int createNamed(const std::string& prefix, int flags, RemoveOnSignal& guard, std::string& path) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    path = prefix + randomName(6);
    guard.arm(path);
    const int fd = openRetrying(path.c_str(), O_CREAT | O_EXCL | O_CLOEXEC | flags, 0600);
    if (fd >= 0) return fd;
    const int err = errno;
    guard.disarm();
    errno = err;
    if (err != EEXIST) return -1;
  }
  return -1;  // errno is EEXIST
}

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
