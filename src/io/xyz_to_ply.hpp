// XYZ / CSV text written as PLY. A PLY header needs the point count before the points, and text
// gives it only at its end: each chunk's points wait, packed as doubles, in an unnamed temporary
// file (so memory stays bounded whatever the input size, standard input included), and finish()
// writes the header and then the points in the requested encoding.
//
// What the PLY file holds: one element "vertex", the points in input order, with
// - x, y, z: the first three columns (whatever the header line calls them), as `float` when
//   every input coordinate was what a float32 writer prints (detail::printsAsFloat) and every
//   new coordinate is finite as a float, else as `double` — decided at the end;
// - one `double` property per further column that the header line names, in order, under the
//   header's name. Every point line must have a number there: a missing or non-numeric value is
//   Error(Kind::Input) naming the line and the column, and nothing is written. Columns beyond
//   the named ones (all of them when there is no header line), '#' comment lines and blank
//   lines are dropped. Columns are copied, never transformed (one named nx is not rotated).
// - the comment line "comment written by vkrot from the XYZ file NAME".
#pragma once

#include <memory>
#include <string>

#include "io/byte_stream.hpp"
#include "io/point_stream.hpp"
#include "io/xyz.hpp"

namespace vkrot::io {

// A writer of `reader`'s points as PLY in `format`: write() adds each chunk's points to the
// temporary file, made in `spoolDirectory` (empty: $TMPDIR, else /tmp); finish() writes the header
// and every point to `out`, then flushes it — nothing reaches `out` before, and a writer
// destroyed without finish() writes nothing. `out` must outlive the writer.
//
// Throws Error(Kind::Input) when a named column would repeat a PLY property name (x, y, z or
// another column) and, from write(), for a named column that is missing or not a number;
// Error(Kind::Io) when the temporary file cannot be made or grow (disk full);
// Error(Kind::InvalidArgument) from write() for a PLY chunk or resized positions.
std::unique_ptr<PointWriter> makeXyzToPlyWriter(ByteSink& out, const XyzReader& reader,
                                                PlyFormat format,
                                                const std::string& spoolDirectory = {});

}  // namespace vkrot::io
