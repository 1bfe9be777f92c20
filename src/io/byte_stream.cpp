#include "io/byte_stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <istream>
#include <ostream>

#include "vkrot/error.hpp"

namespace vkrot::io {

namespace {

[[noreturn]] void throwErrno(const std::string& what, const std::string& name) {
  throw Error(Error::Kind::Io, name + ": " + what + ": " + std::strerror(errno));
}

// The bytes left from the current position when fd is a regular file; nullopt otherwise.
std::optional<std::uint64_t> bytesLeft(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  const off_t pos = ::lseek(fd, 0, SEEK_CUR);
  if (pos < 0 || pos > st.st_size) return std::nullopt;
  ::posix_fadvise(fd, pos, 0, POSIX_FADV_SEQUENTIAL);
  return static_cast<std::uint64_t>(st.st_size - pos);
}

}  // namespace

bool isStdStream(std::string_view path) { return path.empty() || path == "-"; }

FileSource::FileSource(const std::filesystem::path& path) {
  if (path == "-") {
    fd_ = STDIN_FILENO;
    name_ = "<stdin>";
  } else {
    name_ = path.string();
    do fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC); while (fd_ < 0 && errno == EINTR);
    if (fd_ < 0) throwErrno("cannot open for reading", name_);
    owned_ = true;
  }
  size_ = bytesLeft(fd_);
}

FileSource::FileSource(int fd, std::string name)
    : fd_(fd), size_(bytesLeft(fd)), name_(std::move(name)) {}

FileSource::~FileSource() {
  if (owned_) ::close(fd_);
}

std::size_t FileSource::read(std::byte* dst, std::size_t size) {
  for (;;) {
    const ssize_t n = ::read(fd_, dst, size);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno != EINTR) throwErrno("read failed", name_);
  }
}

std::size_t StreamSource::read(std::byte* dst, std::size_t size) {
  in_.read(reinterpret_cast<char*>(dst), static_cast<std::streamsize>(size));
  const auto n = static_cast<std::size_t>(in_.gcount());
  if (in_.bad()) throw Error(Error::Kind::Io, name_ + ": read failed");
  return n;
}

std::size_t MemorySource::read(std::byte* dst, std::size_t size) {
  std::size_t n = std::min(size, bytes_.size() - pos_);
  if (maxRead_ > 0) n = std::min(n, maxRead_);
  if (n > 0) std::memcpy(dst, bytes_.data() + pos_, n);
  pos_ += n;
  return n;
}

std::optional<std::uint64_t> MemorySource::size() const {
  if (!sizeKnown_) return std::nullopt;
  return bytes_.size();
}

FileSink::FileSink(const std::filesystem::path& path) {
  if (path == "-") {
    fd_ = STDOUT_FILENO;
    name_ = "<stdout>";
    return;
  }
  name_ = path.string();
  do fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throwErrno("cannot open for writing", name_);
  owned_ = true;
}

FileSink::FileSink(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}

FileSink::~FileSink() {
  if (owned_) ::close(fd_);
}

void FileSink::write(const std::byte* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd_, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      throwErrno("write failed", name_);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

void StreamSink::write(const std::byte* data, std::size_t size) {
  out_.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out_) throw Error(Error::Kind::Io, "write to output stream failed");
}

void StreamSink::flush() {
  out_.flush();
  if (!out_) throw Error(Error::Kind::Io, "flushing the output stream failed");
}

}  // namespace vkrot::io
