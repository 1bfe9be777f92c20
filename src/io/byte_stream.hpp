// Where the readers get their bytes and where the writers put theirs: a file (by path or by
// descriptor, stdin/stdout included), a std::istream/std::ostream, or memory. Sources are read
// front to back in large blocks and never seeked, so pipes work.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace vkrot::io {

// Whether a path given by a user means standard input / output: empty or "-".
bool isStdStream(std::string_view path);

// A forward-only source of bytes.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  // Reads up to `size` bytes into `dst`; returns how many, 0 only at the end of the input.
  // Throws vkrot::Error(Kind::Io) when the OS reports an error.
  virtual std::size_t read(std::byte* dst, std::size_t size) = 0;
  // The total number of bytes this source will yield from its start, when known in advance (a
  // regular file); nullopt for pipes and streams. Readers check header counts against it.
  virtual std::optional<std::uint64_t> size() const { return std::nullopt; }
  // A name for error messages: the path, "<stdin>", "<stream>", ...
  virtual std::string name() const = 0;
};

// A file read with read(2): opened from a path ("-" is stdin), or an existing descriptor.
class FileSource : public ByteSource {
 public:
  // Opens `path` for reading ("-": standard input, not closed). Throws Error(Kind::Io).
  explicit FileSource(const std::filesystem::path& path);
  // Reads an open descriptor, which this object does not close. `name` is for messages.
  FileSource(int fd, std::string name);
  ~FileSource() override;
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  std::size_t read(std::byte* dst, std::size_t size) override;
  // The bytes from the descriptor's position at construction to the end when it is a regular
  // file, else nullopt (a pipe, a terminal, a socket).
  std::optional<std::uint64_t> size() const override { return size_; }
  std::string name() const override { return name_; }

 private:
  int fd_ = -1;
  bool owned_ = false;
  std::optional<std::uint64_t> size_;
  std::string name_;
};

// A std::istream, read with istream::read. Its size is unknown unless the caller gives it.
class StreamSource : public ByteSource {
 public:
  explicit StreamSource(std::istream& in, std::string name = "<stream>",
                        std::optional<std::uint64_t> size = std::nullopt)
      : in_(in), name_(std::move(name)), size_(size) {}
  // Throws Error(Kind::Io) when the stream goes bad (not at a plain end of file).
  std::size_t read(std::byte* dst, std::size_t size) override;
  std::optional<std::uint64_t> size() const override { return size_; }
  std::string name() const override { return name_; }

 private:
  std::istream& in_;
  std::string name_;
  std::optional<std::uint64_t> size_;
};

// Bytes in memory (not copied: they must outlive the source). With `sizeKnown` false it behaves
// like a pipe, and with `maxRead` > 0 each read returns at most that many bytes (to test refills).
class MemorySource : public ByteSource {
 public:
  explicit MemorySource(std::span<const std::byte> bytes, bool sizeKnown = true,
                        std::size_t maxRead = 0, std::string name = "<memory>")
      : bytes_(bytes), sizeKnown_(sizeKnown), maxRead_(maxRead), name_(std::move(name)) {}
  // The same over the characters of a string.
  explicit MemorySource(std::string_view text, bool sizeKnown = true, std::size_t maxRead = 0,
                        std::string name = "<memory>")
      : MemorySource(std::as_bytes(std::span(text.data(), text.size())), sizeKnown, maxRead,
                     std::move(name)) {}

  std::size_t read(std::byte* dst, std::size_t size) override;
  std::optional<std::uint64_t> size() const override;
  std::string name() const override { return name_; }

 private:
  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
  bool sizeKnown_;
  std::size_t maxRead_;
  std::string name_;
};

// A sink of bytes. Writers buffer their output and hand it over in large blocks.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  // Writes all `size` bytes; throws vkrot::Error(Kind::Io) on failure (disk full, closed pipe).
  virtual void write(const std::byte* data, std::size_t size) = 0;
  // Pushes buffered bytes to the OS or the stream; throws Error(Kind::Io).
  virtual void flush() {}
};

// A file written with write(2): created or truncated from a path ("-" is stdout, not closed), or
// an existing descriptor, which this object does not close.
class FileSink : public ByteSink {
 public:
  explicit FileSink(const std::filesystem::path& path);
  FileSink(int fd, std::string name);
  ~FileSink() override;
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;

  void write(const std::byte* data, std::size_t size) override;

 private:
  int fd_ = -1;
  bool owned_ = false;
  std::string name_;
};

// A std::ostream.
class StreamSink : public ByteSink {
 public:
  explicit StreamSink(std::ostream& out) : out_(out) {}
  void write(const std::byte* data, std::size_t size) override;
  void flush() override;

 private:
  std::ostream& out_;
};

// Appends to a std::string (tests, fuzzing).
class StringSink : public ByteSink {
 public:
  void write(const std::byte* data, std::size_t size) override {
    text.append(reinterpret_cast<const char*>(data), size);
  }
  std::string text;  // everything written so far
};

}  // namespace vkrot::io
