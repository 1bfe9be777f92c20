#include "io/xyz_to_ply.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "io/number_text.hpp"
#include "io/ply.hpp"
#include "io/ply_layout.hpp"
#include "io/scalar_codec.hpp"
#include "io/temp_file.hpp"
#include "io/text_util.hpp"
#include "vkrot/error.hpp"

namespace vkrot::io {

using detail::ChunkAccess;
using detail::ChunkStore;

namespace {

// Points per block when the temporary file is read back.
constexpr std::size_t kBlockRecords = std::size_t{1} << 16;

[[noreturn]] void misuse(const std::string& what) {
  throw Error(Error::Kind::InvalidArgument, "XYZ-to-PLY writer: " + what);
}

// The comment line naming the input; control characters (a newline in a file name would end
// the line early) become '?'.
std::string sourceComment(const std::string& name) {
  if (name == "<stdin>") return "comment written by vkrot from XYZ text on standard input";
  std::string line = "comment written by vkrot from the XYZ file " + name;
  for (char& c : line) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return line;
}

class XyzToPlyWriter final : public PointWriter {
 public:
  XyzToPlyWriter(ByteSink& out, const XyzReader& reader, PlyFormat format,
                 const std::string& spoolDirectory)
      : sink_(out),
        format_(format),
        sourceName_(reader.sourceName()),
        columns_(reader.points().scalarNames),
        spool_(spoolDirectory),
        spoolOut_(spool_.fd(), spool_.name()) {
    std::vector<std::string> names = {"x", "y", "z"};
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (std::find(names.begin(), names.end(), columns_[k]) != names.end()) {
        throw Error(Error::Kind::Input,
                    sourceName_ + ": the header line's column " + std::to_string(k + 4) + ", " +
                        detail::quoted(columns_[k]) +
                        ", repeats a PLY property name (the first three columns become x, y, "
                        "z): rename it to write PLY");
      }
      names.push_back(columns_[k]);
    }
  }

  void write(const Chunk& chunk) override {
    const ChunkStore& s = ChunkAccess::store(chunk);
    if (!s.xyz) misuse("a PLY chunk given to the XYZ-to-PLY writer");
    if (chunk.positions.size() != s.size) {
      misuse("a chunk of " + std::to_string(s.size) + " points has " +
             std::to_string(chunk.positions.size()) + " positions");
    }
    if (s.size == 0) return;
    const std::size_t n = stride();
    records_.resize(s.size * n);
    for (std::size_t i = 0; i < s.size; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double v = chunk.positions[i][c];
        records_[i * n + c] = v;
        asFloat_ = asFloat_ && detail::printsAsFloat(s.readPositions[i][c]) &&
                   std::isfinite(static_cast<float>(v));
      }
    }
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      chunk.scalar(columns_[k], column_);  // Error(Input) naming the line for a non-number
      for (std::size_t i = 0; i < s.size; ++i) records_[i * n + 3 + k] = column_[i];
    }
    spoolOut_.write(reinterpret_cast<const std::byte*>(records_.data()),
                    records_.size() * sizeof(double));
    count_ += s.size;
  }

  void finish() override {
    const PlyHeader h = header();
    PlyWriter writer(sink_, h);
    spool_.rewind();
    FileSource in(spool_.fd(), spool_.name());
    // The records are built in their output types already, so the PLY writer takes them as it
    // takes any element it passes through (hasPositions stays false: nothing to patch).
    Chunk chunk;
    ChunkStore& s = ChunkAccess::store(chunk);
    s.layout = detail::makeLayout(h.elements[0], true);
    const std::size_t outStride = s.layout->stride;
    const std::size_t n = stride();
    std::vector<double> block;
    for (std::uint64_t done = 0; done < count_;) {
      const auto size =
          static_cast<std::size_t>(std::min<std::uint64_t>(kBlockRecords, count_ - done));
      block.resize(size * n);
      readBack(in, reinterpret_cast<std::byte*>(block.data()), block.size() * sizeof(double));
      s.firstRecord = done;
      s.size = size;
      s.data.resize(size * outStride);
      for (std::size_t i = 0; i < size; ++i) {
        std::byte* p = s.data.data() + i * outStride;
        const double* r = block.data() + i * n;
        for (int c = 0; c < 3; ++c) {
          if (asFloat_) {
            detail::storeRaw(p, static_cast<float>(r[c]));
            p += sizeof(float);
          } else {
            detail::storeRaw(p, r[c]);
            p += sizeof(double);
          }
        }
        for (std::size_t k = 3; k < n; ++k, p += sizeof(double)) detail::storeRaw(p, r[k]);
      }
      writer.write(chunk);
      done += size;
    }
    writer.finish();
  }

 private:
  std::size_t stride() const { return 3 + columns_.size(); }

  PlyHeader header() const {
    PlyHeader h;
    h.format = format_;
    h.comments.push_back({sourceComment(sourceName_), 0});
    PlyElement vertex{"vertex", count_, {}};
    const ScalarType xyzType = asFloat_ ? ScalarType::Float32 : ScalarType::Float64;
    for (const char* name : {"x", "y", "z"}) {
      vertex.properties.push_back({name, xyzType, {}, {}, {}});
    }
    for (const std::string& name : columns_) {
      vertex.properties.push_back({name, ScalarType::Float64, {}, {}, {}});
    }
    h.elements.push_back(std::move(vertex));
    return h;
  }

  // Reads exactly `bytes` bytes of the temporary file.
  void readBack(FileSource& in, std::byte* dst, std::size_t bytes) const {
    while (bytes > 0) {
      const std::size_t got = in.read(dst, bytes);
      if (got == 0) {
        throw Error(Error::Kind::Io, spool_.name() + ": ended before the points written to it");
      }
      dst += got;
      bytes -= got;
    }
  }

  ByteSink& sink_;
  PlyFormat format_;
  std::string sourceName_;
  std::vector<std::string> columns_;  // named columns after x, y, z: the extra properties
  detail::TempFile spool_;
  FileSink spoolOut_;            // appends to spool_
  std::vector<double> records_;  // one chunk's points, packed: x, y, z, then each column
  std::vector<double> column_;
  std::uint64_t count_ = 0;
  bool asFloat_ = true;  // every input coordinate float32 text, every new one a finite float
};

}  // namespace

std::unique_ptr<PointWriter> makeXyzToPlyWriter(ByteSink& out, const XyzReader& reader,
                                                PlyFormat format,
                                                const std::string& spoolDirectory) {
  return std::make_unique<XyzToPlyWriter>(out, reader, format, spoolDirectory);
}

}  // namespace vkrot::io
