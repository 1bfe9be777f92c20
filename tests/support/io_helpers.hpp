// Helpers for the io tests: run a reader into a writer over memory, collect what a reader yields,
// and capture the vkrot::Error a bad input raises.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>
#include <gtest/gtest.h>

#include "io/point_stream.hpp"
#include "vkrot/error.hpp"

namespace vkrot::test {

// How the bytes reach the reader: a source of known size (a regular file), or a pipe that hands
// out at most `maxRead` bytes per read (0: all at once).
struct Feed {
  bool sizeKnown = true;
  std::size_t maxRead = 0;
};

inline constexpr Feed kFile{true, 0};
inline constexpr Feed kPipe{false, 0};
inline constexpr Feed kTrickle{false, 7};

using Transform = std::function<void(io::Chunk&)>;

// Reads `input` chunk by chunk (chunk size n), applies `transform` to point chunks, writes to
// memory and returns what was written.
inline std::string convert(const std::string& input, const io::WriteOptions& options = {},
                           std::size_t n = 1000, const Transform& transform = {},
                           Feed feed = kFile) {
  io::MemorySource source(input, feed.sizeKnown, feed.maxRead, "test.ply");
  auto reader = io::openReader(source);
  io::StringSink sink;
  auto writer = io::openWriter(sink, *reader, options);
  io::Chunk chunk;
  while (reader->read(chunk, n)) {
    if (chunk.hasPositions() && transform) transform(chunk);
    writer->write(chunk);
  }
  writer->finish();
  return sink.text;
}

// Everything a reader yields for the points, with the size of each point chunk.
struct ReadPoints {
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> normals;
  std::vector<std::size_t> chunkSizes;  // point chunks only
  std::vector<std::uint64_t> firstRecords;
  std::size_t chunks = 0;  // all chunks, every element
};

inline ReadPoints readAll(const std::string& input, std::size_t n = 1000, Feed feed = kFile) {
  io::MemorySource source(input, feed.sizeKnown, feed.maxRead, "test.ply");
  auto reader = io::openReader(source);
  ReadPoints r;
  io::Chunk chunk;
  while (reader->read(chunk, n)) {
    ++r.chunks;
    if (!chunk.hasPositions()) continue;
    r.chunkSizes.push_back(chunk.size());
    r.firstRecords.push_back(chunk.firstRecord());
    r.positions.insert(r.positions.end(), chunk.positions.begin(), chunk.positions.end());
    r.normals.insert(r.normals.end(), chunk.normals.begin(), chunk.normals.end());
  }
  return r;
}

// The message of the vkrot::Error of `kind` that reading (and writing back) `input` raises;
// a test failure when there is none.
inline std::string errorOf(const std::string& input, Feed feed = kFile,
                           Error::Kind kind = Error::Kind::Input) {
  try {
    convert(input, {}, 1000, {}, feed);
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.kind()), static_cast<int>(kind)) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error";
  return {};
}

}  // namespace vkrot::test
