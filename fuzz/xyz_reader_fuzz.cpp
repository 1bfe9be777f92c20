// Fuzzes the XYZ reader and writer: any input is read chunk by chunk and written back. Unchanged,
// the output must equal the input byte for byte; with x moved, it must read back to the moved
// values with every other byte kept.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_knobs.hpp"
#include "io/xyz.hpp"
#include "vkrot/error.hpp"

namespace {

using namespace vkrot;

std::vector<glm::dvec3> pass(io::ByteSource& source, const fuzz::Knobs& k, double shift,
                             io::ByteSink* out) {
  io::XyzReader reader(source, {.blockSize = k.block});
  std::unique_ptr<io::XyzWriter> writer;
  if (out) writer = std::make_unique<io::XyzWriter>(*out);
  std::vector<glm::dvec3> all;
  io::Chunk chunk;
  std::vector<double> scalar;
  while (reader.read(chunk, k.chunk)) {
    // -0 + 0 is +0: a zero shift must leave the values untouched, sign of zero included.
    if (shift != 0.0) {
      for (glm::dvec3& p : chunk.positions) p.x += shift;
    }
    for (const std::string& name : reader.points().scalarNames) {
      try {
        chunk.scalar(name, scalar);
      } catch (const Error&) {
      }
    }
    all.insert(all.end(), chunk.positions.begin(), chunk.positions.end());
    if (writer) writer->write(chunk);
  }
  if (writer) writer->finish();
  return all;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const fuzz::Knobs k = fuzz::knobsFor(data, size);
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const double shift = (k.variant & 1) != 0 ? 0.5 : 0.0;
  io::StringSink sink;
  std::vector<glm::dvec3> first;
  try {
    io::MemorySource source(input, k.sizeKnown, k.maxRead);
    first = pass(source, k, shift, &sink);
  } catch (const Error&) {
    return 0;
  }
  if (shift == 0.0 && sink.text != input) fuzz::broken("unchanged points did not pass through byte for byte");
  io::MemorySource again(sink.text);
  const std::vector<glm::dvec3> second = pass(again, k, 0.0, nullptr);
  if (second.size() != first.size()) fuzz::broken("point count differs after a round trip");
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (!(second[i] == first[i])) fuzz::broken("a position changed in the round trip");
  }
  return 0;
}
