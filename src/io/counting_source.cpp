#include "io/counting_source.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>

namespace vkrot::io {

CountingSource::CountingSource(const std::string& path)
    : file_(isStdStream(path) ? std::filesystem::path("-") : std::filesystem::path(path)) {}

bool CountingSource::hasBytes() {
  head_.resize(std::size_t{1} << 16);
  std::size_t n = 0;
  while (n < head_.size()) {
    const std::size_t got = file_.read(head_.data() + n, head_.size() - n);
    if (got == 0) break;
    n += got;
  }
  head_.resize(n);
  return n > 0;
}

std::size_t CountingSource::read(std::byte* dst, std::size_t size) {
  std::size_t n = 0;
  if (headPos_ < head_.size()) {
    n = std::min(size, head_.size() - headPos_);
    std::memcpy(dst, head_.data() + headPos_, n);
    headPos_ += n;
  } else {
    n = file_.read(dst, size);
  }
  count_.fetch_add(n, std::memory_order_relaxed);
  return n;
}

}  // namespace vkrot::io
