// Internal: numbers as text — parsing with std::from_chars (locale-independent), printing the
// shortest text that reads back to the same value with std::to_chars.
#pragma once

#include <cstddef>
#include <string_view>

#include "io/scalar_type.hpp"

namespace vkrot::io::detail {

enum class ParseStatus { Ok, NotANumber, OutOfRange };

// Parses all of `text` as a double (an optional leading '+' allowed; "nan" and "inf" accepted).
// A value too small for double becomes a signed zero; too large is OutOfRange.
ParseStatus parseDouble(std::string_view text, double& out);

// Parses all of `text` as a value of `type` and stores it at dst in host byte order. Integers
// must be integers within range; floats as parseDouble, rounded once to float.
ParseStatus parseScalar(std::string_view text, ScalarType type, std::byte* dst);

// Longest text formatScalar / formatDouble produce.
inline constexpr std::size_t kMaxNumberText = 32;

// Prints the value at src (host byte order) into dst; returns the number of characters.
std::size_t formatScalar(const std::byte* src, ScalarType type, char* dst);

// Whether v is what a float32 writer prints: finite as a float, and the shortest text of
// float(v) reads back as v itself (so 0.1 is float data, 4000000.12 is not).
bool printsAsFloat(double v);

// Prints v as the shortest text that reads back as the same double (or float, when asFloat:
// the text of float(v)); returns the number of characters.
std::size_t formatDouble(double v, bool asFloat, char* dst);

}  // namespace vkrot::io::detail
