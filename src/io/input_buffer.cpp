#include "io/input_buffer.hpp"

#include <algorithm>
#include <cstring>

namespace vkrot::io::detail {

InputBuffer::InputBuffer(ByteSource& source, std::size_t blockSize)
    : source_(&source), buffer_(std::max<std::size_t>(blockSize, 64)),
      size_(source.size()), name_(source.name()) {}

bool InputBuffer::more() {
  if (eof_) return false;
  if (end_ == buffer_.size()) {
    if (pos_ > 0) {
      std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
      base_ += pos_;
      end_ -= pos_;
      pos_ = 0;
    } else {
      buffer_.resize(buffer_.size() * 2);
    }
  }
  const std::size_t n = source_->read(buffer_.data() + end_, buffer_.size() - end_);
  if (n == 0) {
    eof_ = true;
    return false;
  }
  end_ += n;
  return true;
}

std::size_t InputBuffer::readInto(std::byte* dst, std::size_t n) {
  std::size_t got = std::min(n, available());
  std::memcpy(dst, buffer_.data() + pos_, got);
  pos_ += got;
  if (got == n) return got;
  // The buffer is empty now: restart it at the current offset, after the direct reads.
  base_ += pos_;
  pos_ = end_ = 0;
  while (got < n && !eof_) {
    const std::size_t k = source_->read(dst + got, n - got);
    if (k == 0) eof_ = true;
    got += k;
    base_ += k;
  }
  return got;
}

bool InputBuffer::fill(std::size_t n) {
  while (available() < n) {
    if (pos_ > 0 && buffer_.size() - pos_ < n) {
      // Move the unconsumed bytes to the front so that the buffer grows only if it must.
      std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
      base_ += pos_;
      end_ -= pos_;
      pos_ = 0;
    }
    if (!more()) return false;
  }
  return true;
}

}  // namespace vkrot::io::detail
