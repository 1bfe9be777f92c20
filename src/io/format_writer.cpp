#include "io/format_writer.hpp"

#include <charconv>
#include <memory>
#include <string>

#include "io/ply.hpp"

namespace vkrot::io {
namespace {

// PLY -> XYZ text: x y z, then nx ny nz when the vertices have normals, each as the shortest
// text of its stored type; other properties and elements are not written.
class PlyToXyzWriter final : public PointWriter {
 public:
  PlyToXyzWriter(ByteSink& out, const PointLayout& layout) : out_(out), layout_(layout) {}

  void write(const Chunk& chunk) override {
    if (!chunk.hasPositions()) return;
    for (std::size_t i = 0; i < chunk.size(); ++i) {
      for (int c = 0; c < 3; ++c) put(chunk.positions[i][c], layout_.positionTypes[c], c > 0);
      if (chunk.hasNormals()) {
        for (int c = 0; c < 3; ++c) put(chunk.normals[i][c], layout_.normalTypes[c], true);
      }
      buffer_ += '\n';
    }
    if (buffer_.size() >= (std::size_t{1} << 20)) flush();
  }
  void finish() override {
    flush();
    out_.flush();
  }

 private:
  void put(double v, ScalarType type, bool space) {
    char text[64];
    char* p = text;
    if (space) *p++ = ' ';
    if (type == ScalarType::Float32) {
      p = std::to_chars(p, text + sizeof text, static_cast<float>(v)).ptr;
    } else {
      p = std::to_chars(p, text + sizeof text, v).ptr;
    }
    buffer_.append(text, p);
  }
  void flush() {
    out_.write(reinterpret_cast<const std::byte*>(buffer_.data()), buffer_.size());
    buffer_.clear();
  }

  ByteSink& out_;
  PointLayout layout_;
  std::string buffer_;
};

}  // namespace

std::string formatName(const PointReader& reader) {
  if (const auto* ply = dynamic_cast<const PlyReader*>(&reader)) {
    return "ply " + std::string(plyFormatName(ply->header().format));
  }
  return "xyz";
}

std::unique_ptr<PointWriter> openWriterFor(ByteSink& out, const PointReader& reader,
                                           OutputFormat format, std::string& name) {
  const bool ply = reader.format() == FileFormat::Ply;
  WriteOptions options;
  options.xyzFloatWhereInputIsFloat = true;
  switch (format) {
    case OutputFormat::Same: name = formatName(reader); break;
    case OutputFormat::Xyz:
      name = "xyz";
      if (ply) return std::make_unique<PlyToXyzWriter>(out, reader.points());
      break;
    case OutputFormat::PlyAscii:
    case OutputFormat::PlyBinaryLittleEndian:
    case OutputFormat::PlyBinaryBigEndian:
      // XYZ input: makeXyzToPlyWriter keeps the points in a temporary file until their count
      // is known.
      options.plyFormat = format == OutputFormat::PlyAscii ? PlyFormat::Ascii
                          : format == OutputFormat::PlyBinaryLittleEndian
                              ? PlyFormat::BinaryLittleEndian
                              : PlyFormat::BinaryBigEndian;
      name = "ply " + std::string(plyFormatName(*options.plyFormat));
      break;
  }
  return openWriter(out, reader, options);
}

void writeEmptyPly(ByteSink& out, PlyFormat format, const std::string& comment) {
  PlyHeader header;
  header.format = format;
  header.comments.push_back({"comment " + comment, 0});
  PlyElement vertex{"vertex", 0, {}};
  for (const char* name : {"x", "y", "z"}) {
    vertex.properties.push_back({name, ScalarType::Float32, std::nullopt, {}, {}});
  }
  header.elements.push_back(std::move(vertex));
  const std::string text = formatPlyHeader(header);
  out.write(reinterpret_cast<const std::byte*>(text.data()), text.size());
}

}  // namespace vkrot::io
