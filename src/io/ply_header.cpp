// The PLY header: parsing, checking, printing, and the per-element layouts derived from it.
#include <algorithm>
#include <charconv>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "io/ply.hpp"
#include "io/ply_layout.hpp"
#include "io/scalar_codec.hpp"
#include "io/text_util.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

std::string_view plyFormatName(PlyFormat format) {
  switch (format) {
    case PlyFormat::Ascii: return "ascii";
    case PlyFormat::BinaryLittleEndian: return "binary_little_endian";
    case PlyFormat::BinaryBigEndian: return "binary_big_endian";
  }
  return "?";
}

const PlyProperty* PlyElement::find(std::string_view propertyName) const {
  for (const PlyProperty& p : properties) {
    if (p.name == propertyName) return &p;
  }
  return nullptr;
}

std::optional<std::size_t> PlyElement::recordSize() const {
  std::size_t size = 0;
  for (const PlyProperty& p : properties) {
    if (p.isList()) return std::nullopt;
    size += sizeOf(p.type);
  }
  return size;
}

std::optional<std::size_t> PlyHeader::vertexIndex() const {
  for (std::size_t i = 0; i < elements.size(); ++i) {
    if (elements[i].name == "vertex") return i;
  }
  return std::nullopt;
}

namespace {

std::string_view spelling(const std::string& read, ScalarType type) {
  if (!read.empty() && parseScalarType(read) == type) return read;
  return plyName(type);
}

}  // namespace

std::string formatPlyHeader(const PlyHeader& header) {
  std::string out = "ply\nformat ";
  out += plyFormatName(header.format);
  out += ' ';
  out += header.version.empty() ? std::string("1.0") : header.version;
  out += '\n';

  std::vector<const PlyComment*> comments;
  for (const PlyComment& c : header.comments) comments.push_back(&c);
  std::stable_sort(comments.begin(), comments.end(),
                   [](const PlyComment* a, const PlyComment* b) { return a->position < b->position; });
  auto next = comments.begin();
  std::size_t declarations = 0;
  auto commentsBefore = [&](std::size_t position) {
    for (; next != comments.end() && (*next)->position <= position; ++next) {
      out += (*next)->line;
      out += '\n';
    }
  };
  for (const PlyElement& e : header.elements) {
    commentsBefore(declarations++);
    out += "element " + e.name + ' ' + std::to_string(e.count) + '\n';
    for (const PlyProperty& p : e.properties) {
      commentsBefore(declarations++);
      out += "property ";
      if (p.isList()) {
        out += "list ";
        out += spelling(p.countTypeName, *p.countType);
        out += ' ';
      }
      out += spelling(p.typeName, p.type);
      out += ' ' + p.name + '\n';
    }
  }
  commentsBefore(std::string::npos);
  out += "end_header\n";
  return out;
}

namespace detail {

std::shared_ptr<const ElementLayout> makeLayout(const PlyElement& element, bool vertex) {
  auto layout = std::make_shared<ElementLayout>();
  layout->name = element.name;
  layout->properties = element.properties;
  layout->vertex = vertex;
  std::size_t offset = 0;
  std::size_t width = 0;
  bool uniform = true;
  for (const PlyProperty& p : element.properties) {
    layout->offsets.push_back(offset);
    const std::size_t w = p.isList() ? sizeOf(*p.countType) : sizeOf(p.type);
    if (p.isList()) layout->fixed = false;
    if (width != 0 && w != width) uniform = false;
    width = w;
    offset += w;
  }
  layout->minSize = offset;
  if (layout->fixed) {
    layout->stride = offset;
    layout->uniformWidth = uniform ? width : 0;
  } else {
    layout->offsets.clear();
  }
  auto indexOf = [&](std::string_view name) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      if (element.properties[i].name == name && !element.properties[i].isList()) return i;
    }
    return std::nullopt;
  };
  if (vertex) {
    layout->xyz = {indexOf("x").value_or(0), indexOf("y").value_or(0), indexOf("z").value_or(0)};
    const auto nx = indexOf("nx"), ny = indexOf("ny"), nz = indexOf("nz");
    if (nx && ny && nz) {
      layout->hasNormals = true;
      layout->normal = {*nx, *ny, *nz};
    }
  }
  return layout;
}

bool sameProperties(const ElementLayout& a, const ElementLayout& b) {
  if (a.properties.size() != b.properties.size()) return false;
  for (std::size_t i = 0; i < a.properties.size(); ++i) {
    const PlyProperty& p = a.properties[i];
    const PlyProperty& q = b.properties[i];
    if (p.name != q.name || p.type != q.type || p.countType != q.countType) return false;
  }
  return true;
}

std::size_t propertyOffset(const ElementLayout& layout, const std::byte* record,
                           std::size_t index) {
  if (layout.fixed) return layout.offsets[index];
  std::size_t offset = 0;
  for (std::size_t j = 0; j < index; ++j) {
    const PlyProperty& p = layout.properties[j];
    if (p.isList()) {
      const auto n = static_cast<std::size_t>(loadCount(record + offset, *p.countType));
      offset += sizeOf(*p.countType) + n * sizeOf(p.type);
    } else {
      offset += sizeOf(p.type);
    }
  }
  return offset;
}

namespace {

// A header longer than this without end_header is rejected rather than buffered.
constexpr std::size_t kMaxHeaderBytes = std::size_t{16} << 20;

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

class HeaderParser {
 public:
  explicit HeaderParser(InputBuffer& input) : input_(input) {}

  std::uint64_t lines() const { return line_; }

  PlyHeader parse() {
    if (input_.atEnd()) fail(1, "empty input: expected a PLY header");
    std::string_view line = nextLine();
    if (stripSpaces(line) != "ply") {
      fail(1, "not a PLY file: the first line is " + detail::quoted(line) + ", expected \"ply\"");
    }
    bool haveFormat = false;
    for (;;) {
      line = nextLine();
      const std::vector<std::string_view> w = splitWords(line);
      if (w.empty()) continue;
      if (w[0] == "end_header") {
        if (w.size() != 1) fail(line_, "unexpected words after end_header");
        break;
      }
      if (w[0] == "comment" || w[0] == "obj_info") {
        header_.comments.push_back({std::string(line), declarations_});
      } else if (w[0] == "format") {
        if (haveFormat) fail(line_, "a second format line");
        if (w.size() != 3) fail(line_, "expected \"format <ascii|binary_little_endian|binary_big_endian> 1.0\"");
        if (w[1] == "ascii") header_.format = PlyFormat::Ascii;
        else if (w[1] == "binary_little_endian") header_.format = PlyFormat::BinaryLittleEndian;
        else if (w[1] == "binary_big_endian") header_.format = PlyFormat::BinaryBigEndian;
        else fail(line_, "unknown format " + detail::quoted(w[1]));
        if (w[2] != "1.0") {
          fail(line_, "PLY version " + detail::quoted(w[2]) + " is not supported: only 1.0");
        }
        header_.version = std::string(w[2]);
        haveFormat = true;
      } else if (w[0] == "element") {
        parseElement(w);
      } else if (w[0] == "property") {
        parseProperty(w);
      } else if (haveFormat && header_.elements.empty()) {
        // Old exporters wrote a free-text line there ("Created by Blender3D 247 - ..."), which
        // PCL and assimp read: kept as a comment, with a warning.
        header_.warnings.push_back(input_.name() + ": line " + std::to_string(line_) +
                                   ": unknown header line " + detail::quoted(line) +
                                   " before the first element: kept as a comment");
        header_.comments.push_back({"comment " + std::string(stripSpaces(line)), declarations_});
      } else {
        fail(line_, "unknown header keyword " + detail::quoted(w[0]) +
                        (haveFormat ? "" : " before the format line"));
      }
    }
    if (!haveFormat) fail(line_, "the header has no format line");
    checkVertex();
    return std::move(header_);
  }

 private:
  [[noreturn]] void fail(std::uint64_t line, const std::string& what) const {
    throw Error(Error::Kind::Input, input_.name() + ": line " + std::to_string(line) + ": " + what);
  }

  // The next header line without its line end ("\n" or "\r\n"), consumed from the input.
  std::string_view nextLine() {
    std::size_t searched = 0;
    for (;;) {
      const char* nl = static_cast<const char*>(
          std::memchr(input_.data() + searched, '\n', input_.available() - searched));
      if (nl != nullptr) {
        std::size_t len = static_cast<std::size_t>(nl - input_.data());
        bytes_ += len + 1;
        if (bytes_ > kMaxHeaderBytes) tooLong();
        lineText_.assign(input_.data(), len);
        input_.consume(len + 1);
        ++line_;
        if (!lineText_.empty() && lineText_.back() == '\r') lineText_.pop_back();
        return lineText_;
      }
      searched = input_.available();
      if (bytes_ + searched > kMaxHeaderBytes) tooLong();
      if (!input_.more()) {
        fail(line_ + 1, "the input ends inside the header: no end_header line (" +
                            std::to_string(line_) + " complete lines read)");
      }
    }
  }

  [[noreturn]] void tooLong() const {
    fail(line_ + 1, "no end_header within the first " + std::to_string(kMaxHeaderBytes >> 20) +
                        " MiB: not a PLY header");
  }

  void parseElement(const std::vector<std::string_view>& w) {
    if (w.size() != 3) fail(line_, "expected \"element <name> <count>\"");
    std::uint64_t count = 0;
    const auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), count);
    if (ec != std::errc{} || ptr != w[2].data() + w[2].size()) {
      fail(line_, "element " + detail::quoted(w[1]) + " has count " + detail::quoted(w[2]) +
                      ", expected a non-negative integer");
    }
    for (const PlyElement& e : header_.elements) {
      if (e.name == w[1]) fail(line_, "a second element named " + detail::quoted(w[1]));
    }
    header_.elements.push_back({std::string(w[1]), count, {}});
    elementLines_.push_back(line_);
    ++declarations_;
  }

  void parseProperty(const std::vector<std::string_view>& w) {
    if (header_.elements.empty()) fail(line_, "a property line before any element line");
    PlyProperty p;
    if (w.size() >= 2 && w[1] == "list") {
      if (w.size() != 5) fail(line_, "expected \"property list <count type> <item type> <name>\"");
      p.countType = typeOf(w[2]);
      if (!isInteger(*p.countType)) {
        fail(line_, "list count type " + detail::quoted(w[2]) + " is not an integer type");
      }
      p.countTypeName = std::string(w[2]);
      p.type = typeOf(w[3]);
      p.typeName = std::string(w[3]);
      p.name = std::string(w[4]);
    } else {
      if (w.size() != 3) fail(line_, "expected \"property <type> <name>\"");
      p.type = typeOf(w[1]);
      p.typeName = std::string(w[1]);
      p.name = std::string(w[2]);
    }
    PlyElement& e = header_.elements.back();
    if (e.find(p.name) != nullptr) {
      fail(line_, "element " + detail::quoted(e.name) + " has a second property named " + detail::quoted(p.name));
    }
    e.properties.push_back(std::move(p));
    ++declarations_;
  }

  ScalarType typeOf(std::string_view word) const {
    const std::optional<ScalarType> t = parseScalarType(word);
    if (!t) fail(line_, "unknown property type " + detail::quoted(word));
    return *t;
  }

  void checkVertex() const {
    const std::optional<std::size_t> v = header_.vertexIndex();
    if (!v) fail(line_, "the header declares no \"vertex\" element");
    const PlyElement& e = header_.elements[*v];
    for (const char* name : {"x", "y", "z"}) {
      const PlyProperty* p = e.find(name);
      if (p == nullptr) {
        fail(elementLines_[*v], "element \"vertex\" has no property \"" + std::string(name) + "\"");
      }
      if (p->isList()) {
        fail(elementLines_[*v], "vertex property \"" + std::string(name) + "\" is a list");
      }
    }
  }

  InputBuffer& input_;
  PlyHeader header_;
  std::string lineText_;
  std::uint64_t line_ = 0;
  std::size_t bytes_ = 0;
  std::size_t declarations_ = 0;
  std::vector<std::uint64_t> elementLines_;
};

}  // namespace

PlyHeader parseHeader(InputBuffer& input, std::uint64_t& lines) {
  HeaderParser parser(input);
  PlyHeader header = parser.parse();
  lines = parser.lines();
  return header;
}

}  // namespace detail
}  // namespace vkrot::io
