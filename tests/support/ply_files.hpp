// Builds PLY files for the tests, and decodes them back, independently of vkrot_io: values are
// encoded with explicit shifts in the requested byte order and printed with printf, so vkrot's
// reader and writer are checked against bytes the test made (and reads) itself.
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
  bool trailingSpace = false;  // ascii: a space after every value, the last of a line too (VCG)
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
      if (ascii) out += f.trailingSpace && !row.empty() ? " \n" : "\n";
    }
  }
  return out;
}

inline std::string plyText(const PlyFile& f) { return plyHeader(f) + plyBody(f); }

inline bool isSignedType(const std::string& t) {
  return t == "char" || t == "int8" || t == "short" || t == "int16" || t == "int" || t == "int32";
}

// The value of type t whose bits are the low bytes of `bits`.
inline double valueOf(const std::string& t, std::uint64_t bits) {
  if (t == "float" || t == "float32") {
    const auto u = static_cast<std::uint32_t>(bits);
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  if (t == "double" || t == "float64") {
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  const int n = typeSize(t);
  if (isSignedType(t) && n < 8 && (bits >> (8 * n - 1)) & 1) {
    return static_cast<double>(static_cast<std::int64_t>(bits | (~std::uint64_t{0} << (8 * n))));
  }
  return static_cast<double>(bits);
}

// The inverse of plyBody: the rows of every element of `layout` (its names, properties and
// record counts; its rows' values are not used) decoded from `body` in `format`, each row as
// plyBody takes it (a list: its length, then its items). Throws std::invalid_argument when the
// body is short or has bytes left over.
inline std::vector<std::vector<std::vector<double>>> plyRows(const PlyFile& layout,
                                                             const std::string& format,
                                                             const std::string& body) {
  std::vector<std::vector<std::vector<double>>> out;
  const bool ascii = format == "ascii";
  const bool big = format == "binary_big_endian";
  std::size_t pos = 0;
  auto value = [&](const std::string& type) {
    if (ascii) {
      const std::size_t start = body.find_first_not_of(" \t\r\n", pos);
      if (start == std::string::npos) throw std::invalid_argument("plyRows: body too short");
      std::size_t end = body.find_first_of(" \t\r\n", start);
      if (end == std::string::npos) end = body.size();
      pos = end;
      return std::stod(body.substr(start, end - start));
    }
    const int n = typeSize(type);
    if (pos + static_cast<std::size_t>(n) > body.size()) {
      throw std::invalid_argument("plyRows: body too short");
    }
    std::uint64_t bits = 0;
    for (int i = 0; i < n; ++i) {
      const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(body[pos + i]));
      bits |= byte << (8 * (big ? n - 1 - i : i));
    }
    pos += static_cast<std::size_t>(n);
    return valueOf(type, bits);
  };
  for (const PlyElem& e : layout.elements) {
    out.emplace_back();
    for (std::size_t r = 0; r < e.rows.size(); ++r) {
      std::vector<double> row;
      for (const PlyProp& p : e.props) {
        if (p.countType.empty()) {
          row.push_back(value(p.type));
        } else {
          row.push_back(value(p.countType));
          const auto n = static_cast<std::size_t>(row.back());
          for (std::size_t i = 0; i < n; ++i) row.push_back(value(p.type));
        }
      }
      out.back().push_back(row);
    }
  }
  const bool rest = ascii ? body.find_first_not_of(" \t\r\n", pos) != std::string::npos
                          : pos != body.size();
  if (rest) throw std::invalid_argument("plyRows: bytes after the last element");
  return out;
}

}  // namespace vkrot::test
