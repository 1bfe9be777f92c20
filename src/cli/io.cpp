#include "io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "text_format.hpp"
#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

// Input read from a pipe grows from this; RowWriter buffers this much.
constexpr std::size_t kBlock = std::size_t{1} << 20;

[[noreturn]] void ioError(const std::string& what, const std::string& name, int err) {
  throw Error(Error::Kind::Io, what + " '" + name + "': " + std::strerror(err));
}

}  // namespace

std::string inputName(std::string_view path) {
  return io::isStdStream(path) ? std::string("<stdin>") : std::string(path);
}

Input::Input(const std::string& path) : name_(inputName(path)) {
  int fd = STDIN_FILENO;
  if (!io::isStdStream(path)) {
    do fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC); while (fd < 0 && errno == EINTR);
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

  buffer_.resize(kBlock);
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

RowWriter::RowWriter(io::ByteSink& out)
    : out_(out), buffer_(std::make_unique_for_overwrite<char[]>(kBlock)) {}

void RowWriter::flush() {
  if (used_ > 0) out_.write(reinterpret_cast<const std::byte*>(buffer_.get()), used_);
  used_ = 0;
  out_.flush();
}

void RowWriter::write(std::string_view bytes) {
  while (!bytes.empty()) {
    if (used_ == kBlock) flush();
    const std::size_t n = std::min(bytes.size(), kBlock - used_);
    std::memcpy(buffer_.get() + used_, bytes.data(), n);
    used_ += n;
    bytes.remove_prefix(n);
  }
}

void RowWriter::writeRow(std::span<const float> values) {
  const std::size_t most = values.size() * (kMaxFloatChars + 1) + 1;
  if (kBlock - used_ < most) flush();
  char* p = buffer_.get() + used_;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) *p++ = ' ';
    p = formatFloat(p, values[i]);
  }
  *p++ = '\n';
  used_ = static_cast<std::size_t>(p - buffer_.get());
}

}  // namespace vkrot::cli
