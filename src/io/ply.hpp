// PLY files (ascii, binary_little_endian, binary_big_endian): the header, a streaming reader and
// a streaming writer. Every element and property is kept, in file order: the element named
// "vertex" (which must have scalar x, y, z) yields point chunks, every other element (faces,
// edges, materials, ...) passes through — byte for byte when the output encoding equals the
// input's, value for value otherwise.
//
// Header shapes accepted: those of Blender, MeshLab/VCG, PCL, Open3D and CloudCompare — both
// spellings of every type (uchar/uint8, float/float32, ...), list properties of any count and item
// type, `comment` and `obj_info` lines anywhere, blank lines, CRLF line ends (the binary data
// then starts after "end_header\r\n"), and the free-text line old Blender exporters wrote
// between the format line and the first element (kept as a comment, with a warning). Format
// version 1.0 only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "io/byte_stream.hpp"
#include "io/chunk.hpp"
#include "io/point_stream.hpp"
#include "io/scalar_type.hpp"

namespace vkrot::io {

namespace detail {
class InputBuffer;
}

// "ascii", "binary_little_endian" or "binary_big_endian".
std::string_view plyFormatName(PlyFormat format);

// One property of an element: a scalar, or a list (a count, then that many items).
struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::Float32;  // the value type; for a list, the item type
  std::optional<ScalarType> countType;    // set for a list: the (integer) type of its count
  // The spellings read ("float" or "float32", ...), written back as they were. Empty: plyName().
  std::string typeName;
  std::string countTypeName;

  // Whether this is a list property.
  bool isList() const { return countType.has_value(); }
};

// One element: its name, record count and properties, in file order.
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  // The property with this name, or nullptr.
  const PlyProperty* find(std::string_view propertyName) const;
  // Bytes of one binary record when no property is a list; nullopt otherwise.
  std::optional<std::size_t> recordSize() const;
};

// A `comment` or `obj_info` line, kept with its place in the header.
struct PlyComment {
  std::string line;          // the whole line without its line end, e.g. "comment made by Blender"
  std::size_t position = 0;  // how many element and property lines precede it
};

// A parsed header.
struct PlyHeader {
  PlyFormat format = PlyFormat::BinaryLittleEndian;
  std::string version = "1.0";  // as read from the format line
  std::vector<PlyElement> elements;
  std::vector<PlyComment> comments;
  // What the reader accepted but a user should hear of, each naming the source and line: a line
  // with an unknown first word between the format line and the first element (old Blender
  // exporters), kept in `comments` as "comment <line>".
  std::vector<std::string> warnings;

  // Index in `elements` of the element named "vertex", or nullopt.
  std::optional<std::size_t> vertexIndex() const;
};

// The header text as the writer writes it: "ply", the format line, then the comments and
// declarations in their original order, "end_header", each ending in "\n".
std::string formatPlyHeader(const PlyHeader& header);

// Reads a PLY file from a forward-only source. The constructor parses the header and checks it:
// a known format of version 1.0, known types, a "vertex" element with scalar x, y, z, no duplicate names, and —
// when the source's size is known — element counts that the bytes after the header can hold.
// read() then yields the records of every element in order (see PointReader and Chunk). Binary
// chunks are decoded in bulk with precomputed offsets when the element has no list property.
//
// Errors (vkrot::Error, Kind::Input) name the source, then "line N" (header and ascii data) or
// "byte offset N" (binary data), then the problem: truncation (which element and record),
// counts that disagree with the data, unknown formats or types, list counts larger than the
// input, non-numeric or out-of-range ascii values, NaN or infinite x, y, z, an empty input, a
// header without end_header, a missing vertex element or x/y/z property. Nothing is allocated
// from a count in the header before it is checked against the bytes present; on a pipe the
// reader reads incrementally and fails at the truncation point.
class PlyReader final : public PointReader {
 public:
  // Parses the header from `in`, which must outlive the reader.
  explicit PlyReader(ByteSource& in, const ReadOptions& options = {});
  // The same over an input buffer already opened (used by openReader after sniffing).
  PlyReader(std::unique_ptr<detail::InputBuffer> input, const ReadOptions& options);
  // Move-only.
  ~PlyReader() override;
  PlyReader(PlyReader&&) noexcept;
  PlyReader& operator=(PlyReader&&) noexcept;

  // The header as read.
  const PlyHeader& header() const;
  FileFormat format() const override { return FileFormat::Ply; }
  const PointLayout& points() const override;
  bool read(Chunk& chunk, std::size_t maxRecords) override;
  std::vector<std::string> warnings() const override { return header().warnings; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a PLY file: the header at construction, then chunks (from a PlyReader of a file with the
// same elements and properties) in order. Values are encoded in `header.format`: records pass
// through byte for byte when it is the input's encoding, else every value is re-encoded (binary
// byte order swapped in bulk; ascii printed as its original text when it came from ascii and is
// unchanged, otherwise as the shortest text that reads back to the same value). Positions and
// normals are taken from the chunk and stored in each property's own type: rounded to nearest
// for float, rounded to the nearest integer for integer types (Error(Kind::InvalidArgument) if out
// of range).
class PlyWriter final : public PointWriter {
 public:
  // `header` is usually the reader's, perhaps with another format or more comments; its elements
  // and properties must be those of the chunks to come. `out` must outlive the writer.
  PlyWriter(ByteSink& out, PlyHeader header);
  // Move-only. Destroying a writer without finish() drops what it still buffers.
  ~PlyWriter() override;
  PlyWriter(PlyWriter&&) noexcept;
  PlyWriter& operator=(PlyWriter&&) noexcept;

  // The header being written.
  const PlyHeader& header() const;
  void write(const Chunk& chunk) override;
  void finish() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot::io
