// Fuzzes the PLY reader and writer: any input is read chunk by chunk and written back (same or
// another encoding, positions moved); when the reader accepted it, the written file must read
// back to the same element counts, positions and normals.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_knobs.hpp"
#include "io/ply.hpp"
#include "vkrot/error.hpp"

namespace {

using namespace vkrot;

struct Values {
  std::vector<std::uint64_t> counts;  // records per element
  std::vector<glm::dvec3> positions, normals;
};

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// Reads everything from `source`; when `out` is set writes it there (moving positions by `shift`).
Values pass(io::ByteSource& source, const fuzz::Knobs& k, io::PlyWriter* (*makeWriter)(const io::PlyHeader&),
            double shift) {
  io::PlyReader reader(source, {.blockSize = k.block});
  io::PlyWriter* writer = makeWriter ? makeWriter(reader.header()) : nullptr;
  Values v;
  v.counts.assign(reader.header().elements.size(), 0);
  io::Chunk chunk;
  std::vector<double> scalar;
  while (reader.read(chunk, k.chunk)) {
    v.counts[chunk.element()] += chunk.size();
    if (chunk.hasPositions()) {
      // -0 + 0 is +0: a zero shift must leave the values untouched, sign of zero included.
      if (shift != 0.0) {
        for (glm::dvec3& p : chunk.positions) p.x += shift;
      }
      for (const std::string& name : reader.points().scalarNames) chunk.scalar(name, scalar);
      v.positions.insert(v.positions.end(), chunk.positions.begin(), chunk.positions.end());
      v.normals.insert(v.normals.end(), chunk.normals.begin(), chunk.normals.end());
    }
    if (writer) writer->write(chunk);
  }
  if (writer) writer->finish();
  return v;
}

io::StringSink* gSink;
io::PlyFormat gFormat;
bool gKeepFormat;
std::unique_ptr<io::PlyWriter> gWriter;

io::PlyWriter* makeWriter(const io::PlyHeader& header) {
  io::PlyHeader h = header;
  if (!gKeepFormat) h.format = gFormat;
  gWriter = std::make_unique<io::PlyWriter>(*gSink, std::move(h));
  return gWriter.get();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::Knobs k = fuzz::knobsFor(data, size);
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  io::StringSink sink;
  gSink = &sink;
  gKeepFormat = (k.variant & 3) == 0;
  gFormat = static_cast<io::PlyFormat>((k.variant & 3) % 3);
  // Moving x by a power of two keeps every float and double exact (away from overflow), and
  // integer coordinates stay integers; such a move may not fit an integer type, then the writer
  // refuses with InvalidArgument.
  const double shift = (k.variant & 4) != 0 ? 2.0 : 0.0;
  Values first;
  try {
    io::MemorySource source(input, k.sizeKnown, k.maxRead);
    first = pass(source, k, makeWriter, shift);
  } catch (const Error&) {
    gWriter.reset();
    return 0;
  }
  gWriter.reset();
  // Accepted: the output must read back, whole, to the same values (rounded to each type).
  io::MemorySource again(sink.text);
  const Values second = pass(again, k, nullptr, 0.0);
  if (second.counts != first.counts) fuzz::broken("element counts differ after a round trip");
  if (second.positions.size() != first.positions.size()) fuzz::broken("point count differs");
  for (std::size_t i = 0; i < first.positions.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      // The written value is the moved value stored in its type: float rounds it.
      const double w = first.positions[i][c];
      const double r = second.positions[i][c];
      if (!(r == w || r == static_cast<double>(static_cast<float>(w)) ||
            r == std::nearbyint(w))) {
        fuzz::broken("a position changed in the round trip");
      }
    }
  }
  for (std::size_t i = 0; i < first.normals.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (!same(first.normals[i][c], second.normals[i][c])) fuzz::broken("a normal changed");
    }
  }
  return 0;
}
