// Internal: what the PLY reader and writer precompute per element — record offsets, swap widths,
// where x, y, z and the normals are — and small helpers shared by both.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/chunk.hpp"
#include "io/input_buffer.hpp"
#include "io/ply.hpp"

namespace vkrot::io::detail {

struct ElementLayout {
  std::string name;
  std::vector<PlyProperty> properties;
  bool fixed = true;             // no list property: every record is `stride` bytes
  std::size_t stride = 0;        // fixed: bytes per record
  std::size_t minSize = 0;       // bytes of the smallest possible record (every list empty)
  std::vector<std::size_t> offsets;  // fixed: byte offset of each property in a record
  std::size_t uniformWidth = 0;  // fixed: the width shared by every property, 0 if they differ
  bool vertex = false;           // the element named "vertex": yields points
  std::array<std::size_t, 3> xyz{};      // vertex: property indices of x, y, z
  bool hasNormals = false;
  std::array<std::size_t, 3> normal{};   // property indices of nx, ny, nz when hasNormals
};

// The layout of `element`; `vertex` marks the element that holds the points (its x, y, z must
// exist: the header parser checks).
std::shared_ptr<const ElementLayout> makeLayout(const PlyElement& element, bool vertex);

// Whether two elements have the same properties (names and types), so their records match.
bool sameProperties(const ElementLayout& a, const ElementLayout& b);

// Byte offset within a record (host byte order, `size` bytes from p) of property `index`, found by
// walking the list counts before it; for fixed layouts, the precomputed offset.
std::size_t propertyOffset(const ElementLayout& layout, const std::byte* record,
                           std::size_t index);

// Parses a header from `input` (consuming it through end_header's line end) and sets `lines` to
// the number of header lines. Throws Error(Input).
PlyHeader parseHeader(InputBuffer& input, std::uint64_t& lines);

// Direct access to a chunk's internals for the readers and writers.
struct ChunkAccess {
  static ChunkStore& store(Chunk& chunk) { return chunk.store_; }
  static const ChunkStore& store(const Chunk& chunk) { return chunk.store_; }
};

// The host's byte order as a PLY binary format.
constexpr PlyFormat kHostBinary = std::endian::native == std::endian::little
                                       ? PlyFormat::BinaryLittleEndian
                                       : PlyFormat::BinaryBigEndian;

}  // namespace vkrot::io::detail
