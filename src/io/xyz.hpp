// XYZ / CSV point text: one point per line, "x y z" separated by spaces, tabs or commas (a comma
// may have spaces around it), then optional extra columns. The reader keeps the chunk's text
// byte-exact and notes where each number is; the writer prints changed coordinates in their place
// and copies every other byte — leading spaces, separators, the rest of the line after z, line
// ends (LF, CRLF or a lone CR), a header line, blank lines and '#' comments — unchanged. A UTF-8
// byte-order mark at the start is skipped when parsing (and written back with the text).
//
// A header line is a first non-blank, non-comment line none of whose fields reads as a number
// ("x,y,z,intensity", "//X Y Z Rf Gf Bf"); its fields name the columns (a leading "//" dropped),
// and Chunk::scalar() parses a named column from the fourth on. Any other line that is not a
// point ("1e 2 3", "1;2;3", "0x1p0 2 3", first line or not) is an error naming its line.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/byte_stream.hpp"
#include "io/chunk.hpp"
#include "io/point_stream.hpp"

namespace vkrot::io {

namespace detail {
class InputBuffer;
}

// Reads XYZ / CSV text from a forward-only source, chunk by chunk. Errors (vkrot::Error,
// Kind::Input) name the source and the line: fewer than three numbers, a field that is not a
// number, NaN or infinite coordinates, an empty input, a line longer than 16 MiB.
class XyzReader final : public PointReader {
 public:
  // Reads ahead to the first point line, to find a header; `in` must outlive the reader.
  explicit XyzReader(ByteSource& in, const ReadOptions& options = {});
  // The same over an input buffer already opened (used by openReader after sniffing).
  XyzReader(std::unique_ptr<detail::InputBuffer> input, const ReadOptions& options);
  // Move-only.
  ~XyzReader() override;
  XyzReader(XyzReader&&) noexcept;
  XyzReader& operator=(XyzReader&&) noexcept;

  // The header line without its line end; empty when there is none.
  const std::string& headerLine() const;
  // The header's fields (empty without a header).
  const std::vector<std::string>& columns() const;
  // The source's name, as messages give it ("scan.xyz", "<stdin>").
  const std::string& sourceName() const;

  FileFormat format() const override { return FileFormat::Xyz; }
  const PointLayout& points() const override;
  // Up to maxRecords points with the lines between them; a last chunk may hold only trailing
  // comment or blank lines (size() == 0).
  bool read(Chunk& chunk, std::size_t maxRecords) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes XYZ chunks back: every byte of the chunk's text, with changed coordinates printed as
// `textType` (Float64: shortest text of the double; Float32: shortest text of float(v)).
// Unchanged coordinates keep their original text. With `floatWhereInputIsFloat`, a changed point
// whose three input values were exactly floats (and whose new values are finite as floats) is
// printed as Float32 (WriteOptions::xyzFloatWhereInputIsFloat).
class XyzWriter final : public PointWriter {
 public:
  // `out` must outlive the writer.
  explicit XyzWriter(ByteSink& out, ScalarType textType = ScalarType::Float64,
                     bool floatWhereInputIsFloat = false);
  // Move-only. Destroying a writer without finish() drops what it still buffers.
  ~XyzWriter() override;
  XyzWriter(XyzWriter&&) noexcept;
  XyzWriter& operator=(XyzWriter&&) noexcept;

  void write(const Chunk& chunk) override;
  void finish() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot::io
