// A file source (a path, or "-" for standard input) that counts the bytes read — for progress
// reports read from another thread — and can tell whether the input has any byte before a
// reader is opened on it.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/byte_stream.hpp"

namespace vkrot::io {

class CountingSource final : public ByteSource {
 public:
  // Opens `path` (empty or "-": standard input). Throws Error(Kind::Io).
  explicit CountingSource(const std::string& path);

  // Reads the first block (kept for read()); false when the input has no bytes at all.
  bool hasBytes();

  std::size_t read(std::byte* dst, std::size_t size) override;
  std::optional<std::uint64_t> size() const override { return file_.size(); }
  std::string name() const override { return file_.name(); }
  // Bytes handed out by read() so far; safe to call from any thread.
  std::uint64_t bytesRead() const { return count_.load(std::memory_order_relaxed); }

 private:
  FileSource file_;
  std::vector<std::byte> head_;
  std::size_t headPos_ = 0;
  std::atomic<std::uint64_t> count_{0};
};

}  // namespace vkrot::io
