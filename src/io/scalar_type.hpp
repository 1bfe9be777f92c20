// The scalar types of PLY properties, their sizes and both spellings of their names.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace vkrot::io {

// A PLY scalar type. XYZ text positions are reported as Float64.
enum class ScalarType : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

// Bytes of one value in binary PLY: 1, 2, 4 or 8.
std::size_t sizeOf(ScalarType type);

// Whether the type is one of the six integer types.
bool isInteger(ScalarType type);

// The PLY 1.0 spelling: "char", "uchar", "short", "ushort", "int", "uint", "float", "double".
std::string_view plyName(ScalarType type);

// Parses either spelling ("uchar" or "uint8", "float" or "float32", ...); nullopt otherwise.
std::optional<ScalarType> parseScalarType(std::string_view name);

}  // namespace vkrot::io
