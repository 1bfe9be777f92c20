// Whole-file input and buffered text output for the vkrot tool; the all-or-nothing output file
// itself is io::OutputFile. Errors throw vkrot::Error(Kind::Io) naming the file and the OS reason.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "io/byte_stream.hpp"

namespace vkrot::cli {

// The name messages use for `path`: "<stdin>" for standard input (io::isStdStream), else the
// path as given.
std::string inputName(std::string_view path);

// The whole of an input, read at once: a regular file is mapped read-only (no copy), standard
// input, a pipe or a device is read into memory. Throws Error(Kind::Io) naming the file.
class Input {
 public:
  explicit Input(const std::string& path);
  ~Input();
  Input(const Input&) = delete;
  Input& operator=(const Input&) = delete;

  std::string_view text() const { return text_; }
  // inputName(path).
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::string buffer_;
  void* map_ = nullptr;
  std::size_t mapSize_ = 0;
  std::string_view text_;
};

// Rows of numbers ("v0 v1 ... vn\n", shortest round-trip floats) and text into a sink (an
// io::OutputFile: all or nothing), gathered in blocks of 1 MiB so that a million rows take a
// few writes. flush() hands over what is buffered; the destructor drops it.
class RowWriter {
 public:
  // `out` must outlive the writer.
  explicit RowWriter(io::ByteSink& out);
  RowWriter(const RowWriter&) = delete;
  RowWriter& operator=(const RowWriter&) = delete;

  void write(std::string_view bytes);
  void writeRow(std::span<const float> values);
  // Writes the buffer to the sink, then flushes the sink. Throws what the sink throws.
  void flush();

 private:
  io::ByteSink& out_;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
};

}  // namespace vkrot::cli
