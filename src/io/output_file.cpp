#include "io/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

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
    fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) ioError("cannot write", name_, errno);
    ownsFd_ = true;
    return;
  }

  // Replace what a symbolic link points to, not the link.
  target_ = path;
  if (exists) {
    char resolved[PATH_MAX];
    if (::realpath(path.c_str(), resolved)) target_ = resolved;
  }
  std::string dir, base;
  splitPath(target_, dir, base);
  std::string temp = dir + "/." + base + ".tmp-XXXXXX";
  fd_ = ::mkostemp(temp.data(), O_CLOEXEC);
  if (fd_ < 0) ioError("cannot write", name_, errno);
  ownsFd_ = true;
  temp_ = temp;

  // mkstemp creates 0600; give the file the target's mode, or what a plain open would give.
  mode_t mode = 0;
  if (exists) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  if (::fchmod(fd_, mode) != 0) fail("cannot write", errno);
}

OutputFile::~OutputFile() {
  if (ownsFd_ && fd_ >= 0) ::close(fd_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void OutputFile::fail(const std::string& what, int err) { ioError(what, name_, err); }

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

void OutputFile::commit() {
  if (ownsFd_) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot write", errno);
  }
  if (!temp_.empty()) {
    if (::rename(temp_.c_str(), target_.c_str()) != 0) fail("cannot write", errno);
    temp_.clear();
  }
}

}  // namespace vkrot::io
