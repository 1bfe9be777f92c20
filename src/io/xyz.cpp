// XYZ / CSV text: a line scanner that records where x, y, z are, and a writer that splices new
// numbers into the original text.
#include "io/xyz.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "io/input_buffer.hpp"
#include "io/number_text.hpp"
#include "io/ply_layout.hpp"
#include "io/text_util.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

using detail::ChunkAccess;
using detail::ChunkStore;

namespace {

constexpr std::size_t kMaxLine = std::size_t{16} << 20;

bool isBlank(char c) { return c == ' ' || c == '\t'; }
bool isSeparator(char c) { return c == ' ' || c == '\t' || c == ','; }
bool endsField(char c) { return isSeparator(c) || c == '\r'; }

enum class LineKind { Blank, Comment, Content };

LineKind classify(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && (isBlank(line[i]) || line[i] == '\r')) ++i;
  if (i == line.size()) return LineKind::Blank;
  return line[i] == '#' ? LineKind::Comment : LineKind::Content;
}

// Whether a field of a first line reads as a number, which makes the line a point line rather
// than a header: the whole field is one ("1", "nan"), or it starts like one ("1;2;3", "1e",
// "0x1p0", "1_000", "-.5m"), while names ("x", "intensity", "info") do not.
bool readsAsNumber(std::string_view field) {
  double v = 0;
  if (detail::parseDouble(field, v) != detail::ParseStatus::NotANumber) return true;
  std::size_t i = 0;
  if (i < field.size() && (field[i] == '+' || field[i] == '-')) ++i;
  if (i < field.size() && field[i] == '.') ++i;
  return i < field.size() && field[i] >= '0' && field[i] <= '9';
}

std::vector<std::string> splitColumns(std::string_view line) {
  std::vector<std::string> columns;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && endsField(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !endsField(line[i])) ++i;
    if (i > start) columns.emplace_back(line.substr(start, i - start));
  }
  if (!columns.empty()) {
    std::string& first = columns.front();
    first.erase(0, first.find_first_not_of('/'));
    if (first.empty()) columns.erase(columns.begin());
  }
  return columns;
}

}  // namespace

struct XyzReader::Impl {
  std::unique_ptr<detail::InputBuffer> input;
  std::string header;
  std::shared_ptr<const std::vector<std::string>> columns;
  PointLayout points;
  std::uint64_t line = 1;  // number of the next line to read
  bool headerPending = false;
  std::size_t bom = 0;  // 3 while a UTF-8 byte-order mark starts the unread input

  explicit Impl(std::unique_ptr<detail::InputBuffer> in) : input(std::move(in)) {
    if (input->atEnd()) {
      throw Error(Error::Kind::Input, input->name() + ": empty input: no points");
    }
    if (input->fill(3) && std::memcmp(input->data(), "\xEF\xBB\xBF", 3) == 0) bom = 3;
    findHeader();
    columns = std::make_shared<const std::vector<std::string>>(splitColumns(header));
    for (std::size_t c = 3; c < columns->size(); ++c) points.scalarNames.push_back((*columns)[c]);
  }

  [[noreturn]] void fail(std::uint64_t atLine, const std::string& what) const {
    throw Error(Error::Kind::Input, input->name() + ": line " + std::to_string(atLine) + ": " + what);
  }

  // Length of the line starting `from` bytes into the buffer, without its line end, and the
  // length of that line end (`ending`: 1 for "\n" or a lone "\r", 0 at the end of the input; a
  // "\r" before "\n" stays in the line, as content that ends a field); reads more as needed.
  // Returns false at the end of the input (nothing left).
  bool peekLine(std::size_t from, std::uint64_t atLine, std::size_t& length, std::size_t& ending) {
    std::size_t searched = from;  // offsets from data(), which refills keep valid
    for (;;) {
      const char* p = input->data();
      const std::size_t avail = input->available();
      const char* nl = static_cast<const char*>(std::memchr(p + searched, '\n', avail - searched));
      const std::size_t limit = nl != nullptr ? static_cast<std::size_t>(nl - p) : avail;
      // A lone CR (old Mac line ends) ends the line too; one at the buffer's end waits for the
      // next byte unless the input ends there.
      bool refilled = false;
      for (std::size_t at = searched; at < limit; ++at) {
        const char* cr = static_cast<const char*>(std::memchr(p + at, '\r', limit - at));
        if (cr == nullptr) break;
        at = static_cast<std::size_t>(cr - p);
        if (at + 1 == avail) {
          if (input->more()) {
            searched = at;
            refilled = true;
            break;
          }
        } else if (p[at + 1] == '\n') {
          continue;
        }
        length = at - from;
        ending = 1;
        return true;
      }
      if (refilled) continue;
      if (nl != nullptr) {
        length = limit - from;
        ending = 1;
        return true;
      }
      searched = avail;
      if (searched - from > kMaxLine) {
        fail(atLine, "a line longer than " + std::to_string(kMaxLine >> 20) + " MiB");
      }
      if (!input->more()) {
        length = input->available() - from;
        ending = 0;
        return length > 0;
      }
    }
  }

  // Looks at the lines before the first content line without consuming them. That line is a
  // header only when none of its fields reads as a number: "x,y,z,intensity" is one, while a
  // corrupt first row ("1e 2 3", "1;2;3") is a point line, rejected with its line number.
  void findHeader() {
    std::size_t at = bom;
    std::uint64_t n = line;
    std::size_t length = 0;
    std::size_t ending = 0;
    while (peekLine(at, n, length, ending)) {
      const std::string_view text(input->data() + at, length);
      if (classify(text) == LineKind::Content) {
        bool anyNumber = false;
        for (const std::string& field : splitColumns(text)) anyNumber |= readsAsNumber(field);
        if (!anyNumber) {
          header = std::string(detail::stripSpaces(text));
          headerPending = true;
        }
        return;
      }
      at += length + ending;
      ++n;
      // Comments and blank lines are buffered while looking ahead; past this much of them, no
      // header is looked for (the lines then stream through like any others).
      if (at > kMaxLine) return;
    }
  }

  // Parses the point on `text` (a line without '\n'), whose first byte is at `base` in the
  // chunk's text; fills the spans and the values.
  void parsePoint(std::string_view text, std::size_t base, std::array<std::uint32_t, 6>& spans,
                  glm::dvec3& value) const {
    std::size_t i = 0;
    while (i < text.size() && isBlank(text[i])) ++i;
    static constexpr const char* kNames[] = {"x", "y", "z"};
    for (int c = 0; c < 3; ++c) {
      if (c > 0) {
        const std::size_t before = i;
        while (i < text.size() && isBlank(text[i])) ++i;
        if (i < text.size() && text[i] == ',') ++i;
        while (i < text.size() && isBlank(text[i])) ++i;
        if (i == before || i == text.size() || text[i] == '\r') {
          fail(line, "expected three numbers x y z, found " + std::to_string(c) + ": " +
                         detail::quoted(detail::stripSpaces(text)));
        }
      }
      const std::size_t start = i;
      while (i < text.size() && !endsField(text[i])) ++i;
      const std::string_view field = text.substr(start, i - start);
      const detail::ParseStatus status = detail::parseDouble(field, value[c]);
      if (status != detail::ParseStatus::Ok) {
        fail(line, std::string(kNames[c]) + " is " + detail::quoted(field) +
                       (status == detail::ParseStatus::OutOfRange ? ", out of range for double"
                                                                  : ", not a number"));
      }
      if (!std::isfinite(value[c])) {
        fail(line, std::string(kNames[c]) + " is " + detail::quoted(field) +
                       ": coordinates must be finite");
      }
      spans[2 * c] = static_cast<std::uint32_t>(base + start);
      spans[2 * c + 1] = static_cast<std::uint32_t>(base + i);
    }
  }

  bool read(Chunk& chunk, std::size_t maxRecords) {
    if (maxRecords == 0) {
      throw Error(Error::Kind::InvalidArgument, "XyzReader::read: maxRecords must be positive");
    }
    chunk.clear();
    ChunkStore& s = ChunkAccess::store(chunk);
    s.xyz = true;
    s.hasPositions = true;
    s.firstLine = line;
    s.columns = columns;
    s.sourceName = input->name();
    std::size_t length = 0;
    std::size_t ending = 0;
    while (s.size < maxRecords && peekLine(0, line, length, ending)) {
      const std::size_t full = length + ending;
      if (s.size > 0 && s.text.size() + full > detail::kMaxChunkText) break;
      // A byte-order mark stays in the text (so it is written back) but is not parsed.
      const std::size_t skip = bom;
      bom = 0;
      const std::size_t base = s.text.size() + skip;
      s.text.append(input->data(), full);
      input->consume(full);
      const std::string_view text = std::string_view(s.text).substr(base, length - skip);
      if (classify(text) == LineKind::Content) {
        if (headerPending) {
          headerPending = false;
        } else {
          std::array<std::uint32_t, 6> spans{};
          glm::dvec3 value{};
          parsePoint(text, base, spans, value);
          s.spans.push_back(spans);
          s.readPositions.push_back(value);
          ++s.size;
        }
      }
      ++line;
    }
    chunk.positions = s.readPositions;
    return s.size > 0 || !s.text.empty();
  }
};

XyzReader::XyzReader(ByteSource& in, const ReadOptions& options)
    : XyzReader(std::make_unique<detail::InputBuffer>(in, options.blockSize), options) {}
XyzReader::XyzReader(std::unique_ptr<detail::InputBuffer> input, const ReadOptions&)
    : impl_(std::make_unique<Impl>(std::move(input))) {}
XyzReader::~XyzReader() = default;
XyzReader::XyzReader(XyzReader&&) noexcept = default;
XyzReader& XyzReader::operator=(XyzReader&&) noexcept = default;

const std::string& XyzReader::headerLine() const { return impl_->header; }
const std::vector<std::string>& XyzReader::columns() const { return *impl_->columns; }
const std::string& XyzReader::sourceName() const { return impl_->input->name(); }
const PointLayout& XyzReader::points() const { return impl_->points; }
bool XyzReader::read(Chunk& chunk, std::size_t maxRecords) {
  return impl_->read(chunk, maxRecords);
}

struct XyzWriter::Impl {
  ByteSink* sink;
  bool asFloat;
  bool floatWhereInputIsFloat;
  std::string buffer;

  // Whether each value is what a float32 writer would have printed (detail::printsAsFloat).
  static bool isFloat(const glm::dvec3& v) {
    return detail::printsAsFloat(v.x) && detail::printsAsFloat(v.y) && detail::printsAsFloat(v.z);
  }

  void put(std::string_view text) {
    buffer.append(text);
    if (buffer.size() >= (std::size_t{1} << 20)) flush();
  }

  void flush() {
    if (!buffer.empty()) sink->write(reinterpret_cast<const std::byte*>(buffer.data()), buffer.size());
    buffer.clear();
  }

  void write(const Chunk& chunk) {
    const ChunkStore& s = ChunkAccess::store(chunk);
    if (!s.xyz) {
      throw Error(Error::Kind::InvalidArgument, "XyzWriter: a PLY chunk given to an XYZ writer");
    }
    if (chunk.positions.size() != s.size) {
      throw Error(Error::Kind::InvalidArgument,
                  "XyzWriter: a chunk of " + std::to_string(s.size) + " points has " +
                      std::to_string(chunk.positions.size()) + " positions");
    }
    const std::string_view text = s.text;
    std::size_t cursor = 0;
    char number[detail::kMaxNumberText];
    for (std::size_t i = 0; i < s.size; ++i) {
      bool pointAsFloat = asFloat;
      if (floatWhereInputIsFloat && !asFloat && isFloat(s.readPositions[i])) {
        pointAsFloat = true;
        for (int c = 0; c < 3; ++c) {
          if (!std::isfinite(static_cast<float>(chunk.positions[i][c]))) pointAsFloat = false;
        }
      }
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t begin = s.spans[i][2 * c];
        const std::uint32_t end = s.spans[i][2 * c + 1];
        put(text.substr(cursor, begin - cursor));
        const double v = chunk.positions[i][c];
        const double was = s.readPositions[i][c];
        if (std::memcmp(&v, &was, sizeof v) == 0) {
          put(text.substr(begin, end - begin));
        } else {
          put(std::string_view(number, detail::formatDouble(v, pointAsFloat, number)));
        }
        cursor = end;
      }
    }
    put(text.substr(cursor));
  }
};

XyzWriter::XyzWriter(ByteSink& out, ScalarType textType, bool floatWhereInputIsFloat)
    : impl_(std::make_unique<Impl>(
          Impl{&out, textType == ScalarType::Float32, floatWhereInputIsFloat, {}})) {}
XyzWriter::~XyzWriter() = default;
XyzWriter::XyzWriter(XyzWriter&&) noexcept = default;
XyzWriter& XyzWriter::operator=(XyzWriter&&) noexcept = default;

void XyzWriter::write(const Chunk& chunk) { impl_->write(chunk); }
void XyzWriter::finish() {
  impl_->flush();
  impl_->sink->flush();
}

}  // namespace vkrot::io
