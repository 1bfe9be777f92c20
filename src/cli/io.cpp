#include "io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "text_format.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

constexpr std::size_t kOutputBuffer = std::size_t{1} << 20;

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

bool isStdStream(std::string_view path) {
  return path.empty() || path == "-";
}

std::string inputName(std::string_view path) {
  return isStdStream(path) ? std::string("<stdin>") : std::string(path);
}

Input::Input(const std::string& path) : name_(inputName(path)) {
  int fd = STDIN_FILENO;
  if (!isStdStream(path)) {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) ioError("cannot read", name_, errno);
  }
  struct Closer {
    int fd;
    ~Closer() {
      if (fd != STDIN_FILENO) ::close(fd);
    }
  } closer{fd};

  struct stat st {};
  if (::fstat(fd, &st) != 0) ioError("cannot read", name_, errno);
  if (S_ISDIR(st.st_mode)) ioError("cannot read", name_, EISDIR);

  // Mapping a file is several times faster than read() into fresh memory: no copy, and no
  // anonymous pages to fault in.
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    const auto size = static_cast<std::size_t>(st.st_size);
    void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (map != MAP_FAILED) {
      map_ = map;
      mapSize_ = size;
      text_ = std::string_view(static_cast<const char*>(map), size);
      return;
    }
  }

  buffer_.resize(kOutputBuffer);
  std::size_t used = 0;
  for (;;) {
    if (used == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    const ssize_t n = ::read(fd, buffer_.data() + used, buffer_.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      ioError("cannot read", name_, errno);
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  buffer_.resize(used);
  text_ = buffer_;
}

Input::~Input() {
  if (map_) ::munmap(map_, mapSize_);
}

Output::Output(const std::string& path) : buffer_(new char[kOutputBuffer]) {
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

Output::~Output() {
  if (ownsFd_ && fd_ >= 0) ::close(fd_);
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void Output::fail(const std::string& what, int err) {
  ioError(what, name_, err);
}

void Output::flush() {
  const char* p = buffer_.get();
  std::size_t left = used_;
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", errno);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  written_ += used_;
  used_ = 0;
}

void Output::write(std::string_view bytes) {
  while (!bytes.empty()) {
    if (used_ == kOutputBuffer) flush();
    const std::size_t n = std::min(bytes.size(), kOutputBuffer - used_);
    std::memcpy(buffer_.get() + used_, bytes.data(), n);
    used_ += n;
    bytes.remove_prefix(n);
  }
}

void Output::writeRow(std::span<const float> values) {
  const std::size_t most = values.size() * (kMaxFloatChars + 1) + 1;
  if (kOutputBuffer - used_ < most) flush();
  char* p = buffer_.get() + used_;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) *p++ = ' ';
    p = formatFloat(p, values[i]);
  }
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buffer_.get());
}

void Output::commit() {
  flush();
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

}  // namespace vkrot::cli
