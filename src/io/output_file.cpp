#include "io/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "io/temp_file.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {
namespace {

[[noreturn]] void ioError(const std::string& what, const std::string& name, int err) {
  throw Error(Error::Kind::Io, what + " '" + name + "': " + std::strerror(err));
}

// The directory part of a path ("." for a bare name) and the file name part.
void splitPath(const std::string& path, std::string& dir, std::string& base) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    dir = ".";
    base = path;
  } else {
    dir = slash == 0 ? "/" : path.substr(0, slash);
    base = path.substr(slash + 1);
  }
}

// The /proc path through which an unnamed file's descriptor can be linked (linkat with
// AT_SYMLINK_FOLLOW; linkat's AT_EMPTY_PATH would need CAP_DAC_READ_SEARCH).
std::string procPath(int fd) {
  return "/proc/self/fd/" + std::to_string(fd);
}

// A system call returning 0 or -1, retried while it fails with EINTR.
template <class F>
int retrying(F call) {
  for (;;) {
    const int r = call();
    if (r == 0 || errno != EINTR) return r;
  }
}

}  // namespace

OutputFile::OutputFile(const std::string& path) {
  if (isStdStream(path)) {
    name_ = "<stdout>";
    fd_ = STDOUT_FILENO;
    return;
  }
  name_ = path;
  struct stat st {};
  const bool exists = ::stat(path.c_str(), &st) == 0;
  if (exists && S_ISDIR(st.st_mode)) ioError("cannot write", name_, EISDIR);
  if (exists && !S_ISREG(st.st_mode)) {
    // A device or pipe: nothing to replace atomically.
    fd_ = detail::openRetrying(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) ioError("cannot write", name_, errno);
    ownsFd_ = true;
    return;
  }

  // Replace what a symbolic link points to, not the link.
  target_ = path;
  targetExisted_ = exists;
  if (exists) {
    char resolved[PATH_MAX];
    if (::realpath(path.c_str(), resolved)) target_ = resolved;
  }
  splitPath(target_, dir_, base_);
  replacing_ = true;

  fd_ = detail::openRetrying(dir_.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
  if (fd_ >= 0 && ::access(procPath(fd_).c_str(), F_OK) != 0) {
    // No /proc to link the file through at the end: use a named one.
    ::close(fd_);
    fd_ = -1;
    errno = EOPNOTSUPP;
  }
  if (fd_ >= 0) {
    unnamed_ = true;
  } else if (detail::tmpfileUnsupported(errno)) {
    openNamedTemp(dir_, base_);
  } else {
    ioError("cannot write", name_, errno);
  }
  ownsFd_ = true;

  // Give the file the target's mode, or what a plain open would give.
  mode_t mode = 0;
  if (exists) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  if (retrying([&] { return ::fchmod(fd_, mode); }) != 0) fail("cannot write", errno);
}

void OutputFile::openNamedTemp(const std::string& dir, const std::string& base) {
  fd_ = detail::createNamed(dir + "/." + base + ".tmp-", O_WRONLY, tempGuard_, temp_);
  if (fd_ < 0) {
    temp_.clear();
    ioError("cannot write", name_, errno);
  }
}

OutputFile::~OutputFile() {
  if (ownsFd_ && fd_ >= 0) ::close(fd_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void OutputFile::fail(const std::string& what, int err) {
  ioError(what, name_, err);
}

void OutputFile::write(const std::byte* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
    written_ += static_cast<std::uint64_t>(n);
  }
}

void OutputFile::linkUnnamed() {
  const std::string source = procPath(fd_);
  const auto link = [&](const std::string& to) {
    return retrying([&] {
      return ::linkat(AT_FDCWD, source.c_str(), AT_FDCWD, to.c_str(), AT_SYMLINK_FOLLOW);
    });
  };
  // A new target: link it in place, in one step.
  if (!targetExisted_) {
    if (link(target_) == 0) return;
    if (errno != EEXIST) fail("cannot write", errno);
    // Someone made it meanwhile (or it is a dangling symbolic link): replace it, as below.
  }
  // Replacing a file: link under a temporary name, then rename over the target (linkat does not
  // replace). A signal between the two removes the name.
  for (int attempt = 0;; ++attempt) {
    temp_ = dir_ + "/." + base_ + ".tmp-" + detail::randomName(6);
    tempGuard_.arm(temp_);
    if (link(temp_) == 0) break;
    const int err = errno;
    tempGuard_.disarm();
    temp_.clear();
    if (err != EEXIST || attempt == 100) fail("cannot write", err);
  }
  if (retrying([&] { return ::rename(temp_.c_str(), target_.c_str()); }) != 0) {
    fail("cannot write", errno);  // the destructor removes temp_
  }
  tempGuard_.disarm();
  temp_.clear();
}

void OutputFile::commit() {
  if (committed_) return;
  if (!replacing_) {
    committed_ = true;
    // Standard output, a device or a pipe.
    if (ownsFd_) {
      const int fd = fd_;
      fd_ = -1;
      if (::close(fd) != 0 && errno != EINTR) fail("cannot write", errno);
    }
    return;
  }
  // On disk before it becomes the target, so that a crash cannot leave a truncated target in
  // place of the old file.
  if (retrying([&] { return ::fsync(fd_); }) != 0) fail("cannot write", errno);
  if (unnamed_) {
    linkUnnamed();
    // fsync has reported any write error; on Linux close releases the descriptor whatever it
    // returns.
    ::close(fd_);
    fd_ = -1;
  } else {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && errno != EINTR) fail("cannot write", errno);
    if (retrying([&] { return ::rename(temp_.c_str(), target_.c_str()); }) != 0) {
      fail("cannot write", errno);
    }
    tempGuard_.disarm();
    temp_.clear();
  }
  committed_ = true;
}

}  // namespace vkrot::io
