// Builds PLY files for the io tests, independently of vkrot_io: values are encoded with explicit
// shifts in the requested byte order and printed with printf, so the reader is checked against
// bytes the test made itself.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkrot::test {

// One property: a scalar ("float", "uint8", ...) or, with countType set, a list.
struct PlyProp {
  PlyProp(std::string t, std::string n, std::string c = {})
      : type(std::move(t)), name(std::move(n)), countType(std::move(c)) {}
  std::string type;
  std::string name;
  std::string countType;  // empty: a scalar
};

// One element with its rows; a row holds each scalar's value and, for a list, its length then
// its items.
struct PlyElem {
  std::string name;
  std::vector<PlyProp> props;
  std::vector<std::vector<double>> rows;
};

struct PlyFile {
  std::string format = "binary_little_endian";
  std::vector<std::string> comments;  // whole lines, written after the format line
  std::vector<PlyElem> elements;
  std::string eol = "\n";  // header line end
};

inline int typeSize(const std::string& t) {
  if (t == "char" || t == "int8" || t == "uchar" || t == "uint8") return 1;
  if (t == "short" || t == "int16" || t == "ushort" || t == "uint16") return 2;
  if (t == "int" || t == "int32" || t == "uint" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  throw std::invalid_argument("typeSize: " + t);
}

inline bool isFloatType(const std::string& t) {
  return t == "float" || t == "float32" || t == "double" || t == "float64";
}

// The bits of v stored as type t (integers truncated toward zero after a range-free cast).
inline std::uint64_t bitsOf(const std::string& t, double v) {
  if (t == "float" || t == "float32") {
    const float f = static_cast<float>(v);
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
  }
  if (t == "double" || t == "float64") {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    return u;
  }
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(v));
}

inline void appendValue(std::string& out, const std::string& type, double v, bool bigEndian) {
  const int n = typeSize(type);
  const std::uint64_t bits = bitsOf(type, v);
  for (int i = 0; i < n; ++i) {
    const int shift = 8 * (bigEndian ? n - 1 - i : i);
    out += static_cast<char>((bits >> shift) & 0xff);
  }
}

inline std::string asciiValue(const std::string& type, double v) {
  char buf[64];
  if (type == "float" || type == "float32") {
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(v)));
  } else if (isFloatType(type)) {
    std::snprintf(buf, sizeof buf, "%.17g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  }
  return buf;
}

inline std::string plyHeader(const PlyFile& f) {
  std::string h = "ply" + f.eol + "format " + f.format + " 1.0" + f.eol;
  for (const std::string& c : f.comments) h += c + f.eol;
  for (const PlyElem& e : f.elements) {
    h += "element " + e.name + " " + std::to_string(e.rows.size()) + f.eol;
    for (const PlyProp& p : e.props) {
      h += "property " + (p.countType.empty() ? "" : "list " + p.countType + " ") + p.type + " " +
           p.name + f.eol;
    }
  }
  return h + "end_header" + f.eol;
}

// The body: binary in the file's byte order, or ascii with values separated by one space and one
// record per line.
inline std::string plyBody(const PlyFile& f) {
  std::string out;
  const bool ascii = f.format == "ascii";
  const bool big = f.format == "binary_big_endian";
  for (const PlyElem& e : f.elements) {
    for (const std::vector<double>& row : e.rows) {
      std::size_t k = 0;
      bool first = true;
      auto value = [&](const std::string& type) {
        const double v = row.at(k++);
        if (ascii) {
          if (!first) out += ' ';
          out += asciiValue(type, v);
        } else {
          appendValue(out, type, v, big);
        }
        first = false;
        return v;
      };
      for (const PlyProp& p : e.props) {
        if (p.countType.empty()) {
          value(p.type);
        } else {
          const auto n = static_cast<std::size_t>(value(p.countType));
          for (std::size_t i = 0; i < n; ++i) value(p.type);
        }
      }
      if (k != row.size()) throw std::invalid_argument("plyBody: row length mismatch");
      if (ascii) out += '\n';
    }
  }
  return out;
}

inline std::string plyText(const PlyFile& f) { return plyHeader(f) + plyBody(f); }

}  // namespace vkrot::test
