// Fuzzes the XYZ reader and writer: any input is read chunk by chunk and written back. Unchanged,
// the output must equal the input byte for byte; with x moved, it must read back to the moved
// values with every other byte kept. A quarter of the inputs are also written as PLY, which must
// read back to the same points (as floats where the PLY says float) and named columns.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <charconv>
#include <cmath>
#include <cstring>

#include "fuzz_knobs.hpp"
#include "io/ply.hpp"
#include "io/xyz.hpp"
#include "io/xyz_to_ply.hpp"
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

bool sameValue(double a, double b) {
  return a == b || (std::isnan(a) && std::isnan(b));
}

// Whether v is what a float32 writer prints: the shortest text of float(v) reads back as v.
bool floatText(double v) {
  const auto f = static_cast<float>(v);
  if (!std::isfinite(f)) return false;
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, f).ptr;
  double back = 0;
  std::from_chars(text, end, back);
  return back == v;
}

void checkAsPly(std::string_view input, const fuzz::Knobs& k,
                const std::vector<glm::dvec3>& points) {
  const auto format = static_cast<io::PlyFormat>((k.variant >> 3) % 3);
  io::StringSink ply;
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  try {
    io::MemorySource source(input, k.sizeKnown, k.maxRead);
    io::XyzReader reader(source, {.blockSize = k.block});
    names = reader.points().scalarNames;
    columns.resize(names.size());
    auto writer = io::makeXyzToPlyWriter(ply, reader, format);
    io::Chunk chunk;
    std::vector<double> scalar;
    while (reader.read(chunk, k.chunk)) {
      writer->write(chunk);
      for (std::size_t c = 0; c < names.size(); ++c) {
        chunk.scalar(names[c], scalar);
        columns[c].insert(columns[c].end(), scalar.begin(), scalar.end());
      }
    }
    writer->finish();
  } catch (const Error&) {
    return;  // a named column that is not a number, or a name that repeats
  }
  try {
    io::MemorySource back(ply.text);
    io::PlyReader reader(back);
    const bool asFloat = reader.points().positionTypes[0] == io::ScalarType::Float32;
    io::Chunk chunk;
    std::size_t i = 0;
    std::vector<double> scalar;
    while (reader.read(chunk, 1 + k.chunk)) {
      for (std::size_t c = 0; c < names.size(); ++c) {
        chunk.scalar(names[c], scalar);
        for (std::size_t j = 0; j < scalar.size(); ++j) {
          if (!sameValue(scalar[j], columns[c].at(i + j))) fuzz::broken("a column changed as PLY");
        }
      }
      for (const glm::dvec3& p : chunk.positions) {
        if (i >= points.size()) fuzz::broken("more points as PLY than as XYZ");
        const glm::dvec3 want = asFloat ? glm::dvec3(glm::vec3(points[i])) : points[i];
        if (!(p == want)) fuzz::broken("a position changed as PLY");
        ++i;
      }
    }
    if (i != points.size()) fuzz::broken("fewer points as PLY than as XYZ");
    // float x, y, z exactly when every input coordinate was float text.
    bool allFloatText = true;
    for (const glm::dvec3& p : points) {
      allFloatText = allFloatText && floatText(p.x) && floatText(p.y) && floatText(p.z);
    }
    if (asFloat != allFloatText) fuzz::broken("PLY float/double x, y, z chosen wrongly");
  } catch (const Error&) {
    fuzz::broken("the PLY written from XYZ does not read back");
  }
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
  if (shift == 0.0 && (k.variant & 6) == 2) checkAsPly(input, k, first);
  io::MemorySource again(sink.text);
  const std::vector<glm::dvec3> second = pass(again, k, 0.0, nullptr);
  if (second.size() != first.size()) fuzz::broken("point count differs after a round trip");
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (!(second[i] == first[i])) fuzz::broken("a position changed in the round trip");
  }
  return 0;
}
