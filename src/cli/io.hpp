// Whole-file input and all-or-nothing output for the vkrot tool. Errors throw
// vkrot::Error(Kind::Io) naming the file and the OS reason.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace vkrot::cli {

// Whether `path` means standard input / output: empty or "-".
bool isStdStream(std::string_view path);
// The name messages use for `path`: "<stdin>" for standard input, else the path as given.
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

// Output text that appears complete or not at all. To a file: written to a temporary file in the
// target's directory and renamed over the target by commit(); if commit() is never reached, the
// destructor removes the temporary file and the target is untouched. A target that exists and is
// not a regular file (a terminal, /dev/null, a pipe) is written directly. To standard output:
// buffered, so callers create the Output only once everything has been computed.
class Output {
 public:
  explicit Output(const std::string& path);
  ~Output();
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  // Appends bytes / one row of numbers ("v0 v1 ... vn\n", shortest round-trip floats).
  void write(std::string_view bytes);
  void writeRow(std::span<const float> values);
  // Flushes, closes and (for a file) renames the temporary file over the target.
  void commit();

  // "<stdout>" or the path as given.
  const std::string& name() const { return name_; }
  std::uint64_t bytesWritten() const { return written_ + used_; }

 private:
  void flush();
  [[noreturn]] void fail(const std::string& what, int err);

  std::string name_;
  std::string target_;  // file to rename over; empty when writing in place
  std::string temp_;    // temporary file, while it exists
  int fd_ = -1;
  bool ownsFd_ = false;
  std::unique_ptr<char[]> buffer_;
  std::size_t used_ = 0;
  std::uint64_t written_ = 0;
};

}  // namespace vkrot::cli
