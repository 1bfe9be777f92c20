#include "io/chunk.hpp"

#include <algorithm>
#include <string>

#include "io/number_text.hpp"
#include "io/ply_layout.hpp"
#include "io/scalar_codec.hpp"
#include "io/text_util.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

Chunk::Chunk() = default;
Chunk::~Chunk() = default;
Chunk::Chunk(Chunk&&) noexcept = default;
Chunk& Chunk::operator=(Chunk&&) noexcept = default;

std::span<const std::byte> Chunk::record(std::size_t i) const {
  const detail::ChunkStore& s = store_;
  if (i >= s.size || s.xyz) {
    throw Error(Error::Kind::InvalidArgument,
                "Chunk::record: index " + std::to_string(i) + " is not a record of this chunk");
  }
  if (s.layout->fixed) {
    return std::span(s.data).subspan(i * s.layout->stride, s.layout->stride);
  }
  return std::span(s.data).subspan(s.offsets[i], s.offsets[i + 1] - s.offsets[i]);
}

std::string Chunk::where(std::size_t i) const {
  const detail::ChunkStore& s = store_;
  if (i >= s.size) {
    throw Error(Error::Kind::InvalidArgument,
                "Chunk::where: index " + std::to_string(i) + " is not a record of this chunk");
  }
  if (s.xyz) {
    const std::string_view before = std::string_view(s.text).substr(0, s.spans[i][0]);
    return "line " + std::to_string(s.firstLine + detail::countLineEnds(before));
  }
  return s.layout->name + " " + std::to_string(s.firstRecord + i);
}

namespace {

bool isSeparator(char c) { return c == ' ' || c == '\t' || c == ','; }

// The `field`th field (0-based) of text that starts with a separator; empty when missing.
std::string_view fieldAfter(std::string_view rest, std::size_t field) {
  std::size_t i = 0;
  for (std::size_t f = 0;; ++f) {
    // One separator run: spaces and tabs around at most one comma.
    bool comma = false;
    while (i < rest.size() && isSeparator(rest[i])) {
      if (rest[i] == ',') {
        if (comma) return {};  // ",," : an empty field
        comma = true;
      }
      ++i;
    }
    const std::size_t start = i;
    while (i < rest.size() && !isSeparator(rest[i])) ++i;
    if (start == i) return {};
    if (f == field) return rest.substr(start, i - start);
  }
}

}  // namespace

void Chunk::scalar(std::string_view name, std::vector<double>& out) const {
  const detail::ChunkStore& s = store_;
  out.resize(s.size);
  if (s.xyz) {
    const std::vector<std::string>* columns = s.columns.get();
    std::size_t column = 0;
    if (columns != nullptr) {
      column = static_cast<std::size_t>(
          std::find(columns->begin(), columns->end(), name) - columns->begin());
    }
    if (columns == nullptr || column >= columns->size() || column < 3) {
      throw Error(Error::Kind::InvalidArgument,
                  "no column " + detail::quoted(name) +
                      " after x, y, z in the header line of " + s.sourceName);
    }
    for (std::size_t i = 0; i < s.size; ++i) {
      const std::size_t zEnd = s.spans[i][5];
      std::size_t lineEnd = s.text.find_first_of("\r\n", zEnd);
      if (lineEnd == std::string::npos) lineEnd = s.text.size();
      const std::string_view rest = std::string_view(s.text).substr(zEnd, lineEnd - zEnd);
      const std::string_view field = fieldAfter(rest, column - 3);
      if (detail::parseDouble(field, out[i]) != detail::ParseStatus::Ok) {
        const auto line =
            s.firstLine + detail::countLineEnds(std::string_view(s.text).substr(0, zEnd));
        throw Error(Error::Kind::Input, s.sourceName + ": line " + std::to_string(line) +
                                            ": column " + detail::quoted(name) + " is " +
                                            (field.empty() ? std::string("missing")
                                                           : detail::quoted(field) +
                                                                 ", not a number"));
      }
    }
    return;
  }
  if (!s.layout) {
    throw Error(Error::Kind::InvalidArgument, "Chunk::scalar: the chunk is empty");
  }
  const detail::ElementLayout& layout = *s.layout;
  std::size_t index = 0;
  while (index < layout.properties.size() && layout.properties[index].name != name) ++index;
  if (index == layout.properties.size() || layout.properties[index].isList()) {
    throw Error(Error::Kind::InvalidArgument, "element " + detail::quoted(layout.name) +
                                                  " has no scalar property " +
                                                  detail::quoted(name));
  }
  const ScalarType type = layout.properties[index].type;
  if (layout.fixed) {
    const std::byte* p = s.data.data() + layout.offsets[index];
    for (std::size_t i = 0; i < s.size; ++i, p += layout.stride) {
      out[i] = detail::loadAsDouble(p, type);
    }
  } else {
    for (std::size_t i = 0; i < s.size; ++i) {
      const std::byte* record = s.data.data() + s.offsets[i];
      out[i] = detail::loadAsDouble(record + detail::propertyOffset(layout, record, index), type);
    }
  }
}

void Chunk::clear() {
  positions.clear();
  normals.clear();
  detail::ChunkStore& s = store_;
  s.element = 0;
  s.firstRecord = 0;
  s.size = 0;
  s.hasPositions = false;
  s.hasNormals = false;
  s.xyz = false;
  s.layout.reset();
  s.data.clear();
  s.offsets.clear();
  s.text.clear();
  s.tokenEnds.clear();
  s.spans.clear();
  s.readPositions.clear();
  s.firstLine = 0;
  s.columns.reset();
}

}  // namespace vkrot::io
