// The streaming PLY writer: the header, then each chunk's records with positions and normals
// stored back into their own types — copied and swapped in bulk for binary output, printed value
// by value for ascii.
#include <algorithm>
#include <array>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>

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

// Output is gathered into blocks of this size; larger binary runs go to the sink directly.
constexpr std::size_t kBufferSize = std::size_t{1} << 16;
// Binary records that need patching or swapping are processed this many bytes at a time.
constexpr std::size_t kBlockBytes = std::size_t{1} << 20;

[[noreturn]] void misuse(const std::string& what) {
  throw Error(Error::Kind::InvalidArgument, "PlyWriter: " + what);
}

// Whether a and b are the same double, bit for bit (so NaN payloads count as unchanged).
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

struct PlyWriter::Impl {
  ByteSink* sink;
  PlyHeader header;
  std::vector<std::shared_ptr<const ElementLayout>> layouts;
  // Per element and property: -1, or 0..2 for x, y, z and 3..5 for nx, ny, nz (vertex only).
  std::vector<std::vector<int>> roles;
  std::unique_ptr<std::byte[]> buffer;
  std::size_t used = 0;
  std::vector<std::byte> scratch;
  std::size_t element = 0;
  std::uint64_t record = 0;
  bool ascii;
  bool swap;

  Impl(ByteSink& out, PlyHeader h)
      : sink(&out), header(std::move(h)), buffer(std::make_unique_for_overwrite<std::byte[]>(kBufferSize)),
        ascii(header.format == PlyFormat::Ascii),
        swap(!ascii && header.format != detail::kHostBinary) {
    const std::optional<std::size_t> vertex = header.vertexIndex();
    for (std::size_t i = 0; i < header.elements.size(); ++i) {
      const PlyElement& e = header.elements[i];
      const bool isVertex = vertex == i;
      if (isVertex) {
        for (const char* name : {"x", "y", "z"}) {
          const PlyProperty* p = e.find(name);
          if (p == nullptr || p->isList()) {
            misuse(std::string("the vertex element has no scalar property ") + name);
          }
        }
      }
      layouts.push_back(detail::makeLayout(e, isVertex));
      const ElementLayout& l = *layouts.back();
      std::vector<int> r(e.properties.size(), -1);
      if (isVertex) {
        for (int c = 0; c < 3; ++c) r[l.xyz[c]] = c;
        if (l.hasNormals) {
          for (int c = 0; c < 3; ++c) r[l.normal[c]] = 3 + c;
        }
      }
      roles.push_back(std::move(r));
    }
    const std::string text = formatPlyHeader(header);
    put(reinterpret_cast<const std::byte*>(text.data()), text.size());
  }

  void flush() {
    if (used > 0) sink->write(buffer.get(), used);
    used = 0;
  }

  void put(const std::byte* p, std::size_t n) {
    if (used + n > kBufferSize) {
      flush();
      if (n >= kBufferSize / 2) {
        sink->write(p, n);
        return;
      }
    }
    std::memcpy(buffer.get() + used, p, n);
    used += n;
  }

  // Room for n more bytes in the buffer (n at most its size).
  char* room(std::size_t n) {
    if (used + n > kBufferSize) flush();
    return reinterpret_cast<char*>(buffer.get() + used);
  }

  void putText(std::string_view text) {
    std::memcpy(room(text.size()), text.data(), text.size());
    used += text.size();
  }

  void putChar(char c) {
    *room(1) = c;
    ++used;
  }

  void putValue(const std::byte* value, ScalarType type) {
    used += detail::formatScalar(value, type, room(detail::kMaxNumberText));
  }

  [[noreturn]] void doesNotFit(const ChunkStore& s, std::size_t i, int role, double v) const {
    static constexpr const char* kNames[] = {"x", "y", "z", "nx", "ny", "nz"};
    const ElementLayout& l = *s.layout;
    const std::size_t prop = role < 3 ? l.xyz[role] : l.normal[role - 3];
    misuse("vertex " + std::to_string(s.firstRecord + i) + ": " + kNames[role] + " = " +
           std::to_string(v) + " does not fit its type " + plyName(l.properties[prop].type).data());
  }

  // Stores the new value of a position or normal component at p when it differs from the value
  // there (so unchanged values keep their exact bytes, NaN payloads included).
  void patchValue(std::byte* p, ScalarType type, double v, const ChunkStore& s, std::size_t i,
                  int role) const {
    if (sameBits(detail::loadAsDouble(p, type), v)) return;
    if (!detail::storeFromDouble(p, type, v)) doesNotFit(s, i, role, v);
  }

  double newValue(const Chunk& chunk, std::size_t i, int role) const {
    return role < 3 ? chunk.positions[i][role] : chunk.normals[i][role - 3];
  }

  // Stores positions and normals into one record (host byte order) at `record`.
  void patchRecord(const Chunk& chunk, std::size_t i, std::byte* rec) const {
    const ChunkStore& s = ChunkAccess::store(chunk);
    const ElementLayout& l = *s.layout;
    const int roleCount = s.hasNormals ? 6 : 3;
    for (int role = 0; role < roleCount; ++role) {
      const std::size_t prop = role < 3 ? l.xyz[role] : l.normal[role - 3];
      patchValue(rec + detail::propertyOffset(l, rec, prop), l.properties[prop].type,
                 newValue(chunk, i, role), s, i, role);
    }
  }

  // Stores positions (or normals) of `n` records whose x, y, z share the storage type T.
  template <class T>
  static void patchTyped(std::byte* rec, std::size_t n, std::size_t stride,
                         const std::array<std::size_t, 3>& off, const glm::dvec3* values) {
    const std::size_t o0 = off[0], o1 = off[1], o2 = off[2];
    for (std::size_t i = 0; i < n; ++i, rec += stride) {
      const glm::dvec3 v = values[i];
      // An unchanged finite value stores its own bits again (float -> double -> float is
      // exact); only a NaN, whose payload a conversion may change, is compared first.
      if constexpr (std::is_same_v<T, float>) {
        if (v.x != v.x || v.y != v.y || v.z != v.z) {
          for (int c = 0; c < 3; ++c) {
            if (!sameBits(static_cast<double>(detail::loadRaw<T>(rec + off[c])), v[c])) {
              detail::storeRaw(rec + off[c], static_cast<T>(v[c]));
            }
          }
          continue;
        }
      }
      detail::storeRaw(rec + o0, static_cast<T>(v.x));
      detail::storeRaw(rec + o1, static_cast<T>(v.y));
      detail::storeRaw(rec + o2, static_cast<T>(v.z));
    }
  }

  // Stores `n` records' positions (and normals) from record `first` on into a block of
  // fixed-size records: typed loops when a triple shares float or double storage.
  void patchFixed(const Chunk& chunk, std::size_t first, std::size_t n, std::byte* block) const {
    const ChunkStore& s = ChunkAccess::store(chunk);
    const ElementLayout& l = *s.layout;
    for (int group = 0; group < (s.hasNormals ? 2 : 1); ++group) {
      const std::array<std::size_t, 3>& props = group == 0 ? l.xyz : l.normal;
      const glm::dvec3* values = (group == 0 ? chunk.positions : chunk.normals).data() + first;
      const std::array<std::size_t, 3> off{l.offsets[props[0]], l.offsets[props[1]],
                                           l.offsets[props[2]]};
      const ScalarType t = l.properties[props[0]].type;
      const bool same = t == l.properties[props[1]].type && t == l.properties[props[2]].type;
      if (same && t == ScalarType::Float32) {
        patchTyped<float>(block, n, l.stride, off, values);
      } else if (same && t == ScalarType::Float64) {
        patchTyped<double>(block, n, l.stride, off, values);
      } else {
        std::byte* rec = block;
        for (std::size_t i = 0; i < n; ++i, rec += l.stride) {
          for (int c = 0; c < 3; ++c) {
            patchValue(rec + off[c], l.properties[props[c]].type, values[i][c], s, first + i,
                       3 * group + c);
          }
        }
      }
    }
  }

  // Swaps every value of a host-order record to the other byte order (counts read first).
  static void swapRecordOut(const ElementLayout& l, std::byte* p) {
    for (const PlyProperty& prop : l.properties) {
      if (!prop.isList()) {
        detail::swapInPlace(p, sizeOf(prop.type));
        p += sizeOf(prop.type);
        continue;
      }
      const std::size_t w = sizeOf(*prop.countType);
      const auto items = static_cast<std::size_t>(detail::loadCount(p, *prop.countType));
      detail::swapInPlace(p, w);
      p += w;
      const std::size_t iw = sizeOf(prop.type);
      detail::swapWords(p, items * iw, iw);
      p += items * iw;
    }
  }

  void writeBinaryFixed(const Chunk& chunk) {
    const ChunkStore& s = ChunkAccess::store(chunk);
    const ElementLayout& l = *s.layout;
    if (!s.hasPositions && !swap) {
      put(s.data.data(), s.data.size());
      return;
    }
    const std::size_t stride = l.stride;
    const std::size_t block = std::max<std::size_t>(1, kBlockBytes / std::max<std::size_t>(stride, 1));
    for (std::size_t first = 0; first < s.size; first += block) {
      const std::size_t n = std::min(block, s.size - first);
      scratch.assign(s.data.begin() + static_cast<std::ptrdiff_t>(first * stride),
                     s.data.begin() + static_cast<std::ptrdiff_t>((first + n) * stride));
      if (s.hasPositions) patchFixed(chunk, first, n, scratch.data());
      if (swap) {
        if (l.uniformWidth != 0) {
          detail::swapWords(scratch.data(), scratch.size(), l.uniformWidth);
        } else {
          std::byte* rec = scratch.data();
          for (std::size_t i = 0; i < n; ++i, rec += stride) swapRecordOut(l, rec);
        }
      }
      put(scratch.data(), scratch.size());
    }
  }

  void writeBinaryVariable(const Chunk& chunk) {
    const ChunkStore& s = ChunkAccess::store(chunk);
    const ElementLayout& l = *s.layout;
    if (!s.hasPositions && !swap) {
      put(s.data.data(), s.data.size());
      return;
    }
    std::size_t i = 0;
    while (i < s.size) {
      // A run of whole records of about a buffer's size.
      std::size_t j = i + 1;
      while (j < s.size && s.offsets[j + 1] - s.offsets[i] <= kBlockBytes) ++j;
      scratch.assign(s.data.begin() + static_cast<std::ptrdiff_t>(s.offsets[i]),
                     s.data.begin() + static_cast<std::ptrdiff_t>(s.offsets[j]));
      for (std::size_t k = i; k < j; ++k) {
        std::byte* rec = scratch.data() + (s.offsets[k] - s.offsets[i]);
        if (s.hasPositions) patchRecord(chunk, k, rec);
        if (swap) swapRecordOut(l, rec);
      }
      put(scratch.data(), scratch.size());
      i = j;
    }
  }

  void writeAscii(const Chunk& chunk) {
    const ChunkStore& s = ChunkAccess::store(chunk);
    const ElementLayout& l = *s.layout;
    const std::vector<int>& role = roles[s.element];
    const bool text = !s.tokenEnds.empty();  // the values came from ascii: their text is kept
    std::size_t token = 0;
    std::byte value[8];
    auto tokenText = [&]() {
      const std::size_t begin = token == 0 ? 0 : s.tokenEnds[token - 1];
      return std::string_view(s.text).substr(begin, s.tokenEnds[token] - begin);
    };
    auto scalar = [&](const std::byte* p, ScalarType type) {
      if (text) putText(tokenText());
      else putValue(p, type);
      ++token;
    };
    for (std::size_t i = 0; i < s.size; ++i) {
      const std::byte* p = s.data.data() + (l.fixed ? i * l.stride : s.offsets[i]);
      for (std::size_t j = 0; j < l.properties.size(); ++j) {
        if (j > 0) putChar(' ');
        const PlyProperty& prop = l.properties[j];
        if (!prop.isList()) {
          const std::size_t w = sizeOf(prop.type);
          if (role[j] >= 0 && s.hasPositions && (role[j] < 3 || s.hasNormals)) {
            const double v = newValue(chunk, i, role[j]);
            if (!sameBits(detail::loadAsDouble(p, prop.type), v)) {
              if (!detail::storeFromDouble(value, prop.type, v)) doesNotFit(s, i, role[j], v);
              putValue(value, prop.type);
              ++token;
              p += w;
              continue;
            }
          }
          scalar(p, prop.type);
          p += w;
          continue;
        }
        const auto items = static_cast<std::size_t>(detail::loadCount(p, *prop.countType));
        scalar(p, *prop.countType);
        p += sizeOf(*prop.countType);
        for (std::size_t k = 0; k < items; ++k) {
          putChar(' ');
          scalar(p, prop.type);
          p += sizeOf(prop.type);
        }
      }
      putChar('\n');
    }
  }

  void skipComplete() {
    while (element < header.elements.size() && record == header.elements[element].count) {
      ++element;
      record = 0;
    }
  }

  void write(const Chunk& chunk) {
    const ChunkStore& s = ChunkAccess::store(chunk);
    if (s.size == 0) return;
    if (s.xyz || !s.layout) misuse("an XYZ chunk given to a PLY writer");
    skipComplete();
    if (element == header.elements.size()) misuse("a chunk after the last element's records");
    if (s.element != element || s.firstRecord != record) {
      misuse("chunk of element " + std::to_string(s.element) + " from record " +
             std::to_string(s.firstRecord) + " out of order: expected element " +
             std::to_string(element) + " (" + detail::quoted(header.elements[element].name) +
             ") from record " + std::to_string(record));
    }
    const PlyElement& e = header.elements[element];
    if (!detail::sameProperties(*s.layout, *layouts[element])) {
      misuse("the chunk's properties differ from those of element " + detail::quoted(e.name) +
             " in the header");
    }
    if (e.count - record < s.size) {
      misuse("element " + detail::quoted(e.name) + " gets more records than its count " +
             std::to_string(e.count));
    }
    if (s.hasPositions && (chunk.positions.size() != s.size ||
                           (s.hasNormals && chunk.normals.size() != s.size))) {
      misuse("a chunk of " + std::to_string(s.size) + " points has " +
             std::to_string(chunk.positions.size()) + " positions and " +
             std::to_string(chunk.normals.size()) + " normals");
    }
    if (ascii) writeAscii(chunk);
    else if (s.layout->fixed) writeBinaryFixed(chunk);
    else writeBinaryVariable(chunk);
    record += s.size;
  }

  void finish() {
    skipComplete();
    if (element < header.elements.size()) {
      misuse("finish: element " + detail::quoted(header.elements[element].name) + " has " +
             std::to_string(record) + " of its " + std::to_string(header.elements[element].count) +
             " records written");
    }
    flush();
    sink->flush();
  }
};

PlyWriter::PlyWriter(ByteSink& out, PlyHeader header)
    : impl_(std::make_unique<Impl>(out, std::move(header))) {}
PlyWriter::~PlyWriter() = default;
PlyWriter::PlyWriter(PlyWriter&&) noexcept = default;
PlyWriter& PlyWriter::operator=(PlyWriter&&) noexcept = default;

const PlyHeader& PlyWriter::header() const { return impl_->header; }
void PlyWriter::write(const Chunk& chunk) { impl_->write(chunk); }
void PlyWriter::finish() { impl_->finish(); }

}  // namespace vkrot::io
