// Internal: loading and storing PLY scalars in host byte order, and byte swapping.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#include "io/scalar_type.hpp"

namespace vkrot::io::detail {

template <class T>
inline T loadRaw(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <class T>
inline void storeRaw(std::byte* p, T v) {
  std::memcpy(p, &v, sizeof v);
}

// The value at p, of the given type, as double (exact for every PLY type).
inline double loadAsDouble(const std::byte* p, ScalarType type) {
  switch (type) {
    case ScalarType::Int8: return loadRaw<std::int8_t>(p);
    case ScalarType::UInt8: return loadRaw<std::uint8_t>(p);
    case ScalarType::Int16: return loadRaw<std::int16_t>(p);
    case ScalarType::UInt16: return loadRaw<std::uint16_t>(p);
    case ScalarType::Int32: return loadRaw<std::int32_t>(p);
    case ScalarType::UInt32: return loadRaw<std::uint32_t>(p);
    case ScalarType::Float32: return loadRaw<float>(p);
    case ScalarType::Float64: return loadRaw<double>(p);
  }
  return 0;
}

// A list count (an integer type) at p; negative counts are returned as such for the caller to
// reject.
inline std::int64_t loadCount(const std::byte* p, ScalarType type) {
  switch (type) {
    case ScalarType::Int8: return loadRaw<std::int8_t>(p);
    case ScalarType::UInt8: return loadRaw<std::uint8_t>(p);
    case ScalarType::Int16: return loadRaw<std::int16_t>(p);
    case ScalarType::UInt16: return loadRaw<std::uint16_t>(p);
    case ScalarType::Int32: return loadRaw<std::int32_t>(p);
    case ScalarType::UInt32: return loadRaw<std::uint32_t>(p);
    default: return -1;  // float count types are rejected by the header parser
  }
}

template <class I>
inline bool storeRounded(std::byte* p, double v) {
  const double r = std::nearbyint(v);
  // The bounds are exact in double for every type up to 32 bits.
  if (!(r >= static_cast<double>(std::numeric_limits<I>::min()) &&
        r <= static_cast<double>(std::numeric_limits<I>::max()))) {
    return false;
  }
  storeRaw(p, static_cast<I>(r));
  return true;
}

// Stores v at p in the given type: float rounds to nearest float, integer types round to nearest
// integer. Returns false (storing nothing) when v does not fit an integer type or is not finite.
inline bool storeFromDouble(std::byte* p, ScalarType type, double v) {
  switch (type) {
    case ScalarType::Int8: return storeRounded<std::int8_t>(p, v);
    case ScalarType::UInt8: return storeRounded<std::uint8_t>(p, v);
    case ScalarType::Int16: return storeRounded<std::int16_t>(p, v);
    case ScalarType::UInt16: return storeRounded<std::uint16_t>(p, v);
    case ScalarType::Int32: return storeRounded<std::int32_t>(p, v);
    case ScalarType::UInt32: return storeRounded<std::uint32_t>(p, v);
    case ScalarType::Float32: storeRaw(p, static_cast<float>(v)); return true;
    case ScalarType::Float64: storeRaw(p, v); return true;
  }
  return false;
}

// Reverses the bytes of one value of `width` bytes (1, 2, 4 or 8) in place.
inline void swapInPlace(std::byte* p, std::size_t width) {
  switch (width) {
    case 2: storeRaw(p, __builtin_bswap16(loadRaw<std::uint16_t>(p))); break;
    case 4: storeRaw(p, __builtin_bswap32(loadRaw<std::uint32_t>(p))); break;
    case 8: storeRaw(p, __builtin_bswap64(loadRaw<std::uint64_t>(p))); break;
    default: break;
  }
}

// Reverses every `width`-byte word of [p, p + bytes) (bytes a multiple of width).
inline void swapWords(std::byte* p, std::size_t bytes, std::size_t width) {
  switch (width) {
    case 2:
      for (std::size_t i = 0; i < bytes; i += 2) {
        storeRaw(p + i, __builtin_bswap16(loadRaw<std::uint16_t>(p + i)));
      }
      break;
    case 4:
      for (std::size_t i = 0; i < bytes; i += 4) {
        storeRaw(p + i, __builtin_bswap32(loadRaw<std::uint32_t>(p + i)));
      }
      break;
    case 8:
      for (std::size_t i = 0; i < bytes; i += 8) {
        storeRaw(p + i, __builtin_bswap64(loadRaw<std::uint64_t>(p + i)));
      }
      break;
    default: break;
  }
}

}  // namespace vkrot::io::detail
