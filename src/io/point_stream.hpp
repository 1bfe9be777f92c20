// The entry point for tools: open a reader on any supported file (the format is recognised from
// its content, so pipes work), open the matching writer, and move chunks from one to the other.
//
//   vkrot::io::FileSource in(path);                     // or StreamSource, "-" for stdin
//   auto reader = vkrot::io::openReader(in);
//   vkrot::io::FileSink out(outPath);
//   auto writer = vkrot::io::openWriter(out, *reader, {.plyFormat = PlyFormat::BinaryLittleEndian});
//   vkrot::io::Chunk chunk;
//   while (reader->read(chunk, 1 << 20)) {
//     if (chunk.hasPositions()) transform(chunk.positions, chunk.normals);
//     writer->write(chunk);
//   }
//   writer->finish();
//
// Memory stays bounded by the chunk size whatever the file size. Errors are vkrot::Error:
// Kind::Input for malformed data (the message names the source, then the line — header, ascii,
// text — or the byte offset — binary — and the problem), Kind::Io for OS errors,
// Kind::InvalidArgument for misuse of the API (chunks out of order, resized positions).
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/byte_stream.hpp"
#include "io/chunk.hpp"
#include "io/scalar_type.hpp"

namespace vkrot::io {

// File formats the readers recognise.
enum class FileFormat {
  Ply,  // starts with the line "ply"
  Xyz,  // anything else: text, one point per line (XYZ, CSV)
};

// The three PLY encodings.
enum class PlyFormat { Ascii, BinaryLittleEndian, BinaryBigEndian };

// Options for readers.
struct ReadOptions {
  // Bytes asked of the source per read (the input buffer grows past it only to hold one record
  // or line that is longer).
  std::size_t blockSize = std::size_t{1} << 20;
};

// Options for openWriter().
struct WriteOptions {
  // PLY: the encoding to write; nullopt keeps the input's (then records pass through byte for
  // byte). Set for XYZ input, the output is PLY in this encoding (makeXyzToPlyWriter).
  std::optional<PlyFormat> plyFormat;
  // XYZ input written as PLY: the directory of the temporary file the points wait in until
  // their count is known; empty: $TMPDIR, else /tmp.
  std::string spoolDirectory = {};
  // XYZ: how changed coordinates are printed: Float64 (shortest text that reads back as the same
  // double) or Float32 (rounded to float, shortest text that reads back as that float).
  ScalarType xyzTextType = ScalarType::Float64;
  // XYZ: print a changed point as Float32 instead when its three input coordinates were float32
  // values (their text reads back as doubles that are exactly floats) and its new coordinates
  // are finite as floats — so float data stays short text while double data keeps its digits.
  bool xyzFloatWhereInputIsFloat = false;
};

// Reads one file's header, then its records chunk by chunk.
class PointReader {
 public:
  virtual ~PointReader() = default;
  // Which kind of file this is.
  virtual FileFormat format() const = 0;
  // The points' count, storage types, normals and named scalars.
  virtual const PointLayout& points() const = 0;
  // Fills `chunk` with the next up to `maxRecords` records (maxRecords > 0) and returns true, or
  // returns false at the end of the file (after checking that nothing follows the data). Chunks
  // come in file order, never spanning two elements. Throws Error(Kind::Input) at malformed data.
  virtual bool read(Chunk& chunk, std::size_t maxRecords) = 0;
  // Messages about what was accepted but deserves a word (PlyHeader::warnings); none for XYZ.
  virtual std::vector<std::string> warnings() const { return {}; }
};

// Writes one file: its header at construction (into the sink's buffer), then chunks in order.
class PointWriter {
 public:
  virtual ~PointWriter() = default;
  // Encodes and writes one chunk as read from the matching reader, with its positions (and
  // normals) replaced. Throws Error(Kind::InvalidArgument) for a chunk out of order or whose
  // positions/normals were resized, Error(Kind::Io) when the sink fails.
  virtual void write(const Chunk& chunk) = 0;
  // Writes what is buffered and checks that every record the header announced was written
  // (Error(Kind::InvalidArgument) otherwise). Call once, after the last chunk.
  virtual void finish() = 0;
};

// Recognises the format from the first bytes ("ply" then a line end: PLY; else XYZ text), and
// returns a reader with the header already parsed. `in` must outlive the reader. An empty input
// is Error(Kind::Input).
std::unique_ptr<PointReader> openReader(ByteSource& in, const ReadOptions& options = {});

// A writer of the same format as `reader`'s file, with its header (PLY: possibly another
// encoding, per `options`), or for XYZ input with `options.plyFormat` set a PLY writer
// (makeXyzToPlyWriter). `out` must outlive the writer.
std::unique_ptr<PointWriter> openWriter(ByteSink& out, const PointReader& reader,
                                        const WriteOptions& options = {});

}  // namespace vkrot::io
