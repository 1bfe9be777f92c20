// Internal: the readers' input buffer over a ByteSource — large reads, no seeking, and growth
// only as real data arrives (never from a count read in a header).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/byte_stream.hpp"

namespace vkrot::io::detail {

class InputBuffer {
 public:
  InputBuffer(ByteSource& source, std::size_t blockSize);

  // The buffered bytes not yet consumed.
  const char* data() const { return reinterpret_cast<const char*>(buffer_.data()) + pos_; }
  std::size_t available() const { return end_ - pos_; }
  void consume(std::size_t n) { pos_ += n; }

  // Tries to have at least `n` bytes buffered; false when the input ends first. The buffer
  // doubles only when it is full of unconsumed data, so its size stays within twice the data.
  bool fill(std::size_t n);
  // Reads one more block (growing the buffer if it is full); false at the end of the input.
  bool more();
  // Moves the next `n` bytes to dst: the buffered ones first, the rest read from the source
  // straight into dst (no copy through the buffer). Returns how many arrived: n, or fewer
  // when the input ends first.
  std::size_t readInto(std::byte* dst, std::size_t n);
  // Whether nothing is left: no buffered byte and the source is exhausted.
  bool atEnd() { return available() == 0 && !more(); }

  // Byte offset from the start of the input of data().
  std::uint64_t offset() const { return base_ + pos_; }
  // The source's total size, when known (a regular file).
  std::optional<std::uint64_t> totalSize() const { return size_; }
  const std::string& name() const { return name_; }

 private:
  ByteSource* source_;
  std::vector<std::byte> buffer_;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  std::uint64_t base_ = 0;  // input offset of buffer_[0]
  bool eof_ = false;
  std::optional<std::uint64_t> size_;
  std::string name_;
};

}  // namespace vkrot::io::detail
