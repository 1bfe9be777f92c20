// The writer for an output format a user names: the input's own, a PLY encoding (XYZ input
// through makeXyzToPlyWriter), or XYZ text (PLY input: its points and normals only); and the
// PLY of zero vertices that an empty input becomes.
#pragma once

#include <memory>
#include <string>

#include "io/byte_stream.hpp"
#include "io/point_stream.hpp"

namespace vkrot::io {

// Output file formats. Same: the input's format and (PLY) encoding.
enum class OutputFormat {
  Same,
  PlyAscii,
  PlyBinaryLittleEndian,
  PlyBinaryBigEndian,
  Xyz,  // "x y z" text lines (PLY input: x y z then nx ny nz when present; nothing else is kept)
};

// "ply binary_little_endian", "xyz", ...: the reader's file format, for reports.
std::string formatName(const PointReader& reader);

// A writer of `format` for the chunks of `reader` into `out` (which must outlive it); `name`
// receives the output's format name (as formatName). XYZ output keeps float32 text short
// (WriteOptions::xyzFloatWhereInputIsFloat).
std::unique_ptr<PointWriter> openWriterFor(ByteSink& out, const PointReader& reader,
                                           OutputFormat format, std::string& name);

// Writes a valid PLY header of zero vertices (float x, y, z) in `format`, with the comment
// line "comment <comment>".
void writeEmptyPly(ByteSink& out, PlyFormat format, const std::string& comment);

}  // namespace vkrot::io
