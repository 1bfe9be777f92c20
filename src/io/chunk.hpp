// A chunk: up to N consecutive records of one element of a point-cloud file, as a reader yields
// them and a writer takes them back.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "io/scalar_type.hpp"

namespace vkrot::io {

namespace detail {

struct ElementLayout;

// An allocator whose resize() leaves new bytes uninitialised (they are overwritten at once), so
// that a chunk refilled to its former size costs no memset.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
  UninitializedAllocator() = default;
  template <class U>
  UninitializedAllocator(const UninitializedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

// The most text one chunk holds: ascii chunks (PLY and XYZ) end early when their text nears the
// range of the 32-bit offsets into it (tokenEnds, spans).
constexpr std::size_t kMaxChunkText = std::size_t{3} << 30;

// Internal: what the readers fill in and the writers read. Not for the pipeline: use Chunk's
// members and accessors.
struct ChunkStore {
  std::size_t element = 0;
  std::uint64_t firstRecord = 0;
  std::size_t size = 0;
  bool hasPositions = false;
  bool hasNormals = false;
  bool xyz = false;                                     // an XYZ chunk (else PLY)
  std::shared_ptr<const ElementLayout> layout;          // PLY: the element's layout
  std::vector<std::byte, UninitializedAllocator<std::byte>> data;  // PLY: records, host order
  std::vector<std::uint64_t> offsets;  // PLY with lists: size + 1 record starts in data
  // Ascii PLY: the text of every value (list counts included) in order, back to back, and the
  // end of each in text. XYZ: the chunk's input text, byte-exact.
  std::string text;
  std::vector<std::uint32_t> tokenEnds;
  // XYZ: per point, the begin and end in text of x, y, z, and the values as read.
  std::vector<std::array<std::uint32_t, 6>> spans;
  std::vector<glm::dvec3> readPositions;
  std::uint64_t firstLine = 0;                              // XYZ: line number of text's start
  std::shared_ptr<const std::vector<std::string>> columns;  // XYZ: header column names
  std::string sourceName;                                   // for messages
  std::uint64_t chunkStart = 0;  // PLY: input byte offset of the chunk's first record
};

struct ChunkAccess;

}  // namespace detail

// What a reader knows about its points before the first chunk.
struct PointLayout {
  // The number of points: the PLY vertex count; nullopt for XYZ text (known only at the end).
  std::optional<std::uint64_t> count;
  // How x, y, z are stored. Float32 and Float64 convert to double exactly; XYZ text is Float64.
  std::array<ScalarType, 3> positionTypes{ScalarType::Float64, ScalarType::Float64,
                                          ScalarType::Float64};
  // Whether the points carry normals nx, ny, nz (PLY only: all three as scalar properties).
  bool hasNormals = false;
  // How nx, ny, nz are stored (meaningful when hasNormals).
  std::array<ScalarType, 3> normalTypes{ScalarType::Float32, ScalarType::Float32,
                                        ScalarType::Float32};
  // The scalar properties other than x, y, z that Chunk::scalar() can decode, in file order (PLY
  // vertex properties; XYZ columns named by a header line, from the fourth column on).
  std::vector<std::string> scalarNames;
};

// Up to N consecutive records of one element. A PLY file yields chunks of every element in file
// order (faces before the vertices, vertices, anything after); an XYZ file yields point chunks,
// each carrying the comment and blank lines read with it. Hand every chunk, in order, to the
// writer. A chunk is meant to be reused: read() refills it, keeping its capacity.
//
// For point chunks (hasPositions()), `positions` (and `normals` when the file has them) hold one
// entry per record, decoded to double exactly. Change them in place — keep their size — and the
// writer writes them back in each property's own storage type; every other byte of the record
// passes through unchanged.
class Chunk {
 public:
  // An empty chunk for PointReader::read() to fill. Move-only (chunks can be large).
  Chunk();
  ~Chunk();
  Chunk(Chunk&&) noexcept;
  Chunk& operator=(Chunk&&) noexcept;

  // x, y, z of each record (point chunks only; empty otherwise).
  std::vector<glm::dvec3> positions;
  // nx, ny, nz of each record when the points have normals; empty otherwise.
  std::vector<glm::dvec3> normals;

  // Index of the element in PlyHeader::elements (0 for XYZ).
  std::size_t element() const { return store_.element; }
  // Index within its element of the chunk's first record.
  std::uint64_t firstRecord() const { return store_.firstRecord; }
  // Number of records in the chunk.
  std::size_t size() const { return store_.size; }
  // Whether this chunk holds points (the PLY vertex element, or XYZ lines).
  bool hasPositions() const { return store_.hasPositions; }
  // Whether `normals` is filled.
  bool hasNormals() const { return store_.hasNormals; }

  // PLY: the records as packed bytes, every value in this machine's byte order (binary files of
  // the other endianness are swapped; ascii values are parsed into their declared types). List
  // properties store their count then their items, in the declared types. Empty for XYZ.
  std::span<const std::byte> records() const { return store_.data; }
  // PLY: the bytes of record i (as records()). Throws Error(InvalidArgument) for i >= size().
  std::span<const std::byte> record(std::size_t i) const;

  // The named scalar property of every record as double: a PLY property of this chunk's element
  // (not a list), or for XYZ a column named by the header line (its text parsed as a number).
  // Throws Error(InvalidArgument) when there is no such property, Error(Input) when an XYZ
  // column is missing or not a number on some line (naming the line).
  void scalar(std::string_view name, std::vector<double>& out) const;

  // Where record i is, for messages about it: "line N" (XYZ: its line in the input) or, for
  // PLY, "<element> N" (its index in the element, from 0: "vertex 12"). Throws
  // Error(InvalidArgument) for i >= size().
  std::string where(std::size_t i) const;

  // Empties the chunk, keeping its capacity.
  void clear();

 private:
  friend struct detail::ChunkAccess;
  detail::ChunkStore store_;
};

}  // namespace vkrot::io
