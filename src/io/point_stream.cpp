#include "io/point_stream.hpp"

#include <algorithm>
#include <cstring>

#include "io/input_buffer.hpp"
#include "io/ply.hpp"
#include "io/xyz.hpp"
#include "io/xyz_to_ply.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

std::unique_ptr<PointReader> openReader(ByteSource& in, const ReadOptions& options) {
  auto input = std::make_unique<detail::InputBuffer>(in, options.blockSize);
  if (input->atEnd()) throw Error(Error::Kind::Input, in.name() + ": empty input");
  input->fill(4);
  const std::string_view start(input->data(), std::min<std::size_t>(input->available(), 4));
  if (start.size() == 4 && start.starts_with("ply") &&
      (start[3] == '\n' || start[3] == '\r' || start[3] == ' ' || start[3] == '\t')) {
    return std::make_unique<PlyReader>(std::move(input), options);
  }
  return std::make_unique<XyzReader>(std::move(input), options);
}

std::unique_ptr<PointWriter> openWriter(ByteSink& out, const PointReader& reader,
                                        const WriteOptions& options) {
  if (const auto* ply = dynamic_cast<const PlyReader*>(&reader)) {
    PlyHeader header = ply->header();
    if (options.plyFormat) header.format = *options.plyFormat;
    return std::make_unique<PlyWriter>(out, std::move(header));
  }
  const auto* xyz = dynamic_cast<const XyzReader*>(&reader);
  if (xyz && options.plyFormat) {
    return makeXyzToPlyWriter(out, *xyz, *options.plyFormat, options.spoolDirectory);
  }
  return std::make_unique<XyzWriter>(out, options.xyzTextType, options.xyzFloatWhereInputIsFloat);
}

}  // namespace vkrot::io
