// The streaming PLY reader: header checks against the input size, bulk decoding of fixed-size
// binary records, a record walker for elements with lists, and an ascii tokenizer.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "io/input_buffer.hpp"
#include "io/number_text.hpp"
#include "io/ply.hpp"
#include "io/ply_layout.hpp"
#include "io/scalar_codec.hpp"
#include "io/text_util.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

using detail::ChunkAccess;
using detail::ChunkStore;
using detail::ElementLayout;

namespace {

// a * b + c, saturating at the largest uint64.
std::uint64_t mulAdd(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r) || __builtin_add_overflow(r, c, &r)) {
    return std::numeric_limits<std::uint64_t>::max();
  }
  return r;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

// An ascii value longer than this is rejected instead of buffered.
constexpr std::size_t kMaxToken = 4096;

template <class T>
void extract3(const std::byte* base, std::size_t stride, std::size_t n,
              const std::array<std::size_t, 3>& off, glm::dvec3* out) {
  for (std::size_t i = 0; i < n; ++i, base += stride) {
    out[i] = glm::dvec3(detail::loadRaw<T>(base + off[0]), detail::loadRaw<T>(base + off[1]),
                        detail::loadRaw<T>(base + off[2]));
  }
}

// Decodes three scalar properties of every fixed-size record into `out`.
void extractFixed(const ElementLayout& layout, const std::byte* data, std::size_t n,
                  const std::array<std::size_t, 3>& props, glm::dvec3* out) {
  const std::array<std::size_t, 3> off{layout.offsets[props[0]], layout.offsets[props[1]],
                                       layout.offsets[props[2]]};
  const ScalarType t0 = layout.properties[props[0]].type;
  const bool same = t0 == layout.properties[props[1]].type && t0 == layout.properties[props[2]].type;
  if (same && t0 == ScalarType::Float32) return extract3<float>(data, layout.stride, n, off, out);
  if (same && t0 == ScalarType::Float64) return extract3<double>(data, layout.stride, n, off, out);
  for (std::size_t i = 0; i < n; ++i, data += layout.stride) {
    for (int c = 0; c < 3; ++c) {
      out[i][c] = detail::loadAsDouble(data + off[c], layout.properties[props[c]].type);
    }
  }
}

// The same for records of any layout, at their offsets.
void extractWalked(const ElementLayout& layout, const ChunkStore& s,
                   const std::array<std::size_t, 3>& props, glm::dvec3* out) {
  for (std::size_t i = 0; i < s.size; ++i) {
    const std::byte* record = s.data.data() + s.offsets[i];
    for (int c = 0; c < 3; ++c) {
      out[i][c] = detail::loadAsDouble(record + detail::propertyOffset(layout, record, props[c]),
                                       layout.properties[props[c]].type);
    }
  }
}

}  // namespace

struct PlyReader::Impl {
  std::unique_ptr<detail::InputBuffer> input;
  PlyHeader header;
  std::vector<std::shared_ptr<const ElementLayout>> layouts;
  PointLayout points;
  std::uint64_t line = 1;  // ascii: the line the tokenizer is on
  std::size_t element = 0;
  std::uint64_t record = 0;  // records of `element` already read
  std::uint64_t dataStart = 0;
  bool swap = false;
  bool finished = false;

  explicit Impl(std::unique_ptr<detail::InputBuffer> in) : input(std::move(in)) {
    std::uint64_t headerLines = 0;
    header = detail::parseHeader(*input, headerLines);
    line = headerLines + 1;
    dataStart = input->offset();
    swap = header.format != PlyFormat::Ascii && header.format != detail::kHostBinary;
    const std::size_t vertex = *header.vertexIndex();
    for (std::size_t i = 0; i < header.elements.size(); ++i) {
      const PlyElement& e = header.elements[i];
      if (e.properties.empty() && e.count > 0) {
        fail(headerLines, "element " + detail::quoted(e.name) + " has " + std::to_string(e.count) +
                              " records but no properties");
      }
      layouts.push_back(detail::makeLayout(e, i == vertex));
    }
    const ElementLayout& v = *layouts[vertex];
    points.count = header.elements[vertex].count;
    for (int c = 0; c < 3; ++c) points.positionTypes[c] = v.properties[v.xyz[c]].type;
    points.hasNormals = v.hasNormals;
    if (v.hasNormals) {
      for (int c = 0; c < 3; ++c) points.normalTypes[c] = v.properties[v.normal[c]].type;
    }
    for (const PlyProperty& p : v.properties) {
      if (!p.isList() && p.name != "x" && p.name != "y" && p.name != "z") {
        points.scalarNames.push_back(p.name);
      }
    }
    checkSize(headerLines);
  }

  bool binary() const { return header.format != PlyFormat::Ascii; }

  [[noreturn]] void fail(std::uint64_t where, const std::string& what) const {
    throw Error(Error::Kind::Input, input->name() + (binary() ? ": byte offset " : ": line ") +
                                        std::to_string(where) + ": " + what);
  }
  [[noreturn]] void failLine(std::uint64_t atLine, const std::string& what) const {
    throw Error(Error::Kind::Input,
                input->name() + ": line " + std::to_string(atLine) + ": " + what);
  }

  std::string recordName(std::uint64_t r) const {
    return "element " + detail::quoted(header.elements[element].name) + " record " +
           std::to_string(r) + " of " + std::to_string(header.elements[element].count);
  }

  // With a known input size, no element count may promise more records than the bytes left can
  // hold (checked before anything is allocated from a count).
  void checkSize(std::uint64_t headerLines) const {
    const std::optional<std::uint64_t> total = input->totalSize();
    if (!total) return;
    const std::uint64_t remaining = *total >= dataStart ? *total - dataStart : 0;
    std::uint64_t need = 0;
    bool fixed = true;
    for (std::size_t i = 0; i < header.elements.size(); ++i) {
      const PlyElement& e = header.elements[i];
      const ElementLayout& l = *layouts[i];
      fixed = fixed && l.fixed;
      // Binary: each record's fixed part; ascii: each value is a character and a separator
      // (the last one's separator may be missing: one byte of slack).
      const std::uint64_t perRecord = binary() ? l.minSize : 2 * l.properties.size();
      const std::uint64_t start = need;
      need = mulAdd(e.count, perRecord, need);
      const std::uint64_t slack = binary() ? 0 : 1;
      if (need > remaining + slack) {
        const std::string what = "element " + detail::quoted(e.name) + " declares " +
                                 std::to_string(e.count) + " records of at least " +
                                 std::to_string(perRecord) +
                                 (binary() ? " bytes" : " bytes of text") + " each, but only " +
                                 std::to_string(remaining > start ? remaining - start : 0) +
                                 " bytes of the input remain for it (input size " +
                                 std::to_string(*total) + "): truncated, or a wrong count";
        if (binary()) fail(dataStart + std::min(start, remaining), what);
        failLine(headerLines, what);
      }
    }
    if (binary() && fixed && need < remaining) {
      fail(dataStart + need, std::to_string(remaining - need) +
                                 " bytes follow the last element's data: the element counts "
                                 "disagree with the data");
    }
  }

  void truncated(std::uint64_t r, std::uint64_t recordStart) const {
    fail(input->offset() + input->available(),
         "the input ends inside " + recordName(r) + " (which starts at byte offset " +
             std::to_string(recordStart) + "): truncated, or a wrong count");
  }

  // --- binary, no list property: whole records copied in bulk, swapped in bulk.
  void readFixed(ChunkStore& s, std::size_t n) {
    const ElementLayout& l = *s.layout;
    const std::size_t stride = l.stride;
    std::size_t got = 0;
    if (input->totalSize()) {
      // The size was checked against the file's: read the records straight into the chunk.
      const std::uint64_t start = input->offset();
      const std::size_t at = s.data.size();
      s.data.resize(at + n * stride);
      const std::size_t bytes = input->readInto(s.data.data() + at, n * stride);
      if (bytes < n * stride) truncated(record + bytes / stride, start + bytes / stride * stride);
      got = n;
    }
    while (got < n) {
      if (!input->fill(stride)) truncated(record + got, input->offset());
      const std::size_t k = std::min(n - got, input->available() / stride);
      const auto* from = reinterpret_cast<const std::byte*>(input->data());
      s.data.insert(s.data.end(), from, from + k * stride);
      input->consume(k * stride);
      got += k;
    }
    if (!swap) return;
    if (l.uniformWidth != 0) {
      detail::swapWords(s.data.data(), s.data.size(), l.uniformWidth);
      return;
    }
    std::byte* p = s.data.data();
    for (std::size_t i = 0; i < n; ++i, p += stride) {
      for (std::size_t j = 0; j < l.properties.size(); ++j) {
        detail::swapInPlace(p + l.offsets[j], sizeOf(l.properties[j].type));
      }
    }
  }

  // --- binary with lists: each record walked, its list lengths checked before its bytes are read.
  void readVariable(ChunkStore& s, std::size_t n) {
    const ElementLayout& l = *s.layout;
    const std::optional<std::uint64_t> total = input->totalSize();
    s.offsets.push_back(0);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t start = input->offset();
      std::size_t size = 0;
      for (const PlyProperty& p : l.properties) {
        const std::size_t w = sizeOf(p.isList() ? *p.countType : p.type);
        if (!input->fill(size + w)) truncated(record + i, start);
        if (!p.isList()) {
          size += w;
          continue;
        }
        std::byte count[8];
        std::memcpy(count, input->data() + size, w);
        if (swap) detail::swapInPlace(count, w);
        const std::int64_t items = detail::loadCount(count, *p.countType);
        if (items < 0) {
          fail(start + size, recordName(record + i) + ": list " + detail::quoted(p.name) +
                                 " has a negative length " + std::to_string(items));
        }
        const std::uint64_t bytes = static_cast<std::uint64_t>(items) * sizeOf(p.type);
        if (total && start + size + w + bytes > *total) {
          fail(start + size, recordName(record + i) + ": list " + detail::quoted(p.name) +
                                 " has length " + std::to_string(items) + " (" +
                                 std::to_string(bytes) + " bytes), more than the " +
                                 std::to_string(*total - std::min(*total, start + size + w)) +
                                 " bytes left in the input");
        }
        size += w + static_cast<std::size_t>(bytes);
      }
      if (!input->fill(size)) truncated(record + i, start);
      const auto* from = reinterpret_cast<const std::byte*>(input->data());
      const std::size_t at = s.data.size();
      s.data.insert(s.data.end(), from, from + size);
      input->consume(size);
      s.offsets.push_back(s.data.size());
      if (swap) swapRecord(l, s.data.data() + at);
    }
  }

  // Swaps every value of one record in place; counts are read after they are swapped.
  static void swapRecord(const ElementLayout& l, std::byte* p) {
    for (const PlyProperty& prop : l.properties) {
      if (!prop.isList()) {
        detail::swapInPlace(p, sizeOf(prop.type));
        p += sizeOf(prop.type);
        continue;
      }
      const std::size_t w = sizeOf(*prop.countType);
      detail::swapInPlace(p, w);
      const auto items = static_cast<std::size_t>(detail::loadCount(p, *prop.countType));
      p += w;
      const std::size_t iw = sizeOf(prop.type);
      detail::swapWords(p, items * iw, iw);
      p += items * iw;
    }
  }

  // --- ascii: whitespace-separated values; the text of each is kept for ascii output.
  // The next value, valid until the next call; false at the end of the input.
  bool nextToken(std::string_view& token) {
    for (;;) {
      const char* p = input->data();
      const char* end = p + input->available();
      while (p < end && isSpace(*p)) {
        if (*p == '\n') ++line;
        ++p;
      }
      input->consume(static_cast<std::size_t>(p - input->data()));
      if (p < end) break;
      if (!input->more()) return false;
    }
    std::size_t n = 0;
    for (;;) {
      const char* p = input->data();
      const std::size_t avail = input->available();
      while (n < avail && !isSpace(p[n])) ++n;
      if (n < avail) break;
      if (n > kMaxToken) failLine(line, "a value longer than " + std::to_string(kMaxToken) +
                                            " characters: " + detail::quoted({p, n}));
      if (!input->more()) break;
    }
    token = std::string_view(input->data(), n);
    input->consume(n);
    return true;
  }

  void readAsciiValue(ChunkStore& s, std::uint64_t r, const PlyProperty& p, ScalarType type,
                      bool coordinate) {
    std::string_view token;
    if (!nextToken(token)) {
      failLine(line, "the input ends inside " + recordName(r) + " (at property " +
                         detail::quoted(p.name) + "): truncated, or a wrong count");
    }
    const std::size_t at = s.data.size();
    s.data.resize(at + sizeOf(type));
    const detail::ParseStatus status = detail::parseScalar(token, type, s.data.data() + at);
    if (status != detail::ParseStatus::Ok) {
      failLine(line, recordName(r) + ", property " + detail::quoted(p.name) + ": " +
                         detail::quoted(token) +
                         (status == detail::ParseStatus::OutOfRange ? " is out of range for "
                                                                    : " is not a valid ") +
                         plyName(type).data());
    }
    if (coordinate && !std::isfinite(detail::loadAsDouble(s.data.data() + at, type))) {
      failLine(line, recordName(r) + ": " + p.name + " is " + detail::quoted(token) +
                         ": coordinates must be finite");
    }
    s.text.append(token);
    s.tokenEnds.push_back(static_cast<std::uint32_t>(s.text.size()));
  }

  std::size_t readAscii(ChunkStore& s, std::size_t n) {
    const ElementLayout& l = *s.layout;
    const std::optional<std::uint64_t> total = input->totalSize();
    if (!l.fixed) s.offsets.push_back(0);
    std::size_t i = 0;
    for (; i < n && s.text.size() < detail::kMaxChunkText; ++i) {
      for (std::size_t j = 0; j < l.properties.size(); ++j) {
        const PlyProperty& p = l.properties[j];
        const bool coordinate = l.vertex && (j == l.xyz[0] || j == l.xyz[1] || j == l.xyz[2]);
        if (!p.isList()) {
          readAsciiValue(s, record + i, p, p.type, coordinate);
          continue;
        }
        const std::size_t at = s.data.size();
        readAsciiValue(s, record + i, p, *p.countType, false);
        const std::int64_t items = detail::loadCount(s.data.data() + at, *p.countType);
        if (items < 0) {
          failLine(line, recordName(record + i) + ": list " + detail::quoted(p.name) +
                             " has a negative length " + std::to_string(items));
        }
        // Each item takes at least a character and a separator.
        const std::uint64_t left = total ? *total - std::min(*total, input->offset()) : 0;
        if (total && static_cast<std::uint64_t>(items) > left) {
          failLine(line, recordName(record + i) + ": list " + detail::quoted(p.name) +
                             " has length " + std::to_string(items) + ", more values than the " +
                             std::to_string(left) + " bytes left in the input can hold");
        }
        for (std::int64_t k = 0; k < items; ++k) readAsciiValue(s, record + i, p, p.type, false);
      }
      if (!l.fixed) s.offsets.push_back(s.data.size());
    }
    return i;
  }

  void checkFinite(const ChunkStore& s, const std::vector<glm::dvec3>& positions) const {
    for (std::size_t i = 0; i < s.size; ++i) {
      const glm::dvec3& p = positions[i];
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) continue;
      const int c = !std::isfinite(p.x) ? 0 : !std::isfinite(p.y) ? 1 : 2;
      const std::uint64_t recordStart =
          s.chunkStart + (s.layout->fixed ? i * s.layout->stride : s.offsets[i]);
      fail(recordStart, recordName(s.firstRecord + i) + ": " + "xyz"[c] + " is " +
                            std::to_string(p[c]) + ": coordinates must be finite");
    }
  }

  void checkEnd() {
    if (binary()) {
      if (!input->atEnd()) {
        fail(input->offset(), "data follows the last element (" +
                                  std::to_string(input->available()) +
                                  " bytes or more): the element counts disagree with the data");
      }
      return;
    }
    std::string_view token;
    if (nextToken(token)) {
      failLine(line, "data follows the last element: " + detail::quoted(token) +
                         ": the element counts disagree with the data");
    }
  }

  bool read(Chunk& chunk, std::size_t maxRecords) {
    if (maxRecords == 0) {
      throw Error(Error::Kind::InvalidArgument, "PlyReader::read: maxRecords must be positive");
    }
    // Keep the point vectors' contents so that resizing them to the same size costs nothing.
    std::vector<glm::dvec3> positions = std::move(chunk.positions);
    std::vector<glm::dvec3> normals = std::move(chunk.normals);
    chunk.clear();
    chunk.positions = std::move(positions);
    chunk.normals = std::move(normals);
    while (element < header.elements.size() && record == header.elements[element].count) {
      ++element;
      record = 0;
    }
    if (element == header.elements.size()) {
      chunk.positions.clear();
      chunk.normals.clear();
      if (!finished) {
        checkEnd();
        finished = true;
      }
      return false;
    }
    ChunkStore& s = ChunkAccess::store(chunk);
    s.element = element;
    s.firstRecord = record;
    s.layout = layouts[element];
    s.sourceName = input->name();
    s.chunkStart = input->offset();
    const ElementLayout& l = *s.layout;
    const auto n = static_cast<std::size_t>(
        std::min<std::uint64_t>(maxRecords, header.elements[element].count - record));
    if (!binary()) {
      s.size = readAscii(s, n);
    } else if (l.fixed) {
      readFixed(s, n);
      s.size = n;
    } else {
      readVariable(s, n);
      s.size = n;
    }
    if (l.vertex) {
      s.hasPositions = true;
      s.hasNormals = l.hasNormals;
      chunk.positions.resize(s.size);
      if (l.fixed) {
        extractFixed(l, s.data.data(), s.size, l.xyz, chunk.positions.data());
      } else {
        extractWalked(l, s, l.xyz, chunk.positions.data());
      }
      if (binary()) checkFinite(s, chunk.positions);
      if (l.hasNormals) {
        chunk.normals.resize(s.size);
        if (l.fixed) {
          extractFixed(l, s.data.data(), s.size, l.normal, chunk.normals.data());
        } else {
          extractWalked(l, s, l.normal, chunk.normals.data());
        }
      } else {
        chunk.normals.clear();
      }
    } else {
      chunk.positions.clear();
      chunk.normals.clear();
    }
    record += s.size;
    return true;
  }
};

PlyReader::PlyReader(ByteSource& in, const ReadOptions& options)
    : PlyReader(std::make_unique<detail::InputBuffer>(in, options.blockSize), options) {}

PlyReader::PlyReader(std::unique_ptr<detail::InputBuffer> input, const ReadOptions&)
    : impl_(std::make_unique<Impl>(std::move(input))) {}

PlyReader::~PlyReader() = default;
PlyReader::PlyReader(PlyReader&&) noexcept = default;
PlyReader& PlyReader::operator=(PlyReader&&) noexcept = default;

const PlyHeader& PlyReader::header() const { return impl_->header; }
const PointLayout& PlyReader::points() const { return impl_->points; }
bool PlyReader::read(Chunk& chunk, std::size_t maxRecords) {
  return impl_->read(chunk, maxRecords);
}

}  // namespace vkrot::io
