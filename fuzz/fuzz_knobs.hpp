// Shared by the fuzz targets: options derived from a hash of the input, so that the seed corpus
// stays plain files and every input still exercises several chunk sizes and feeds.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>

namespace vkrot::fuzz {

struct Knobs {
  std::size_t chunk;      // records per chunk: 1..64
  bool sizeKnown;         // a regular file, or a pipe
  std::size_t maxRead;    // bytes per read (0: all): refills at every offset
  unsigned variant;       // target-specific choice (output format, transform)
  std::size_t block;      // the reader's read size: 64 B .. 8 KiB, so buffers refill and grow
};

inline Knobs knobsFor(const std::uint8_t* data, std::size_t size) {
  std::uint32_t h = 2166136261u;  // FNV-1a
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 16777619u;
  return {1 + (h & 63), ((h >> 6) & 1) != 0, ((h >> 7) & 1) != 0 ? 1 + ((h >> 8) & 15) : 0,
          (h >> 12) & 0xff, std::size_t{64} << ((h >> 20) & 7)};
}

// A broken invariant: report and abort, so that libFuzzer records the input.
[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

}  // namespace vkrot::fuzz
