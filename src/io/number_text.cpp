#include "io/number_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <system_error>

#include "io/scalar_codec.hpp"

namespace vkrot::io::detail {

namespace {

std::string_view withoutPlus(std::string_view text) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  return text;
}

// from_chars reports both underflow and overflow as result_out_of_range; a negative exponent
// tells underflow (round to zero) from overflow.
bool isUnderflow(std::string_view text) {
  const std::size_t e = text.find_first_of("eE");
  return e != std::string_view::npos && e + 1 < text.size() && text[e + 1] == '-';
}

template <class F>
ParseStatus parseFloating(std::string_view text, F& out) {
  text = withoutPlus(text);
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  if (ptr != end || text.empty()) return ParseStatus::NotANumber;
  if (ec == std::errc::result_out_of_range) {
    if (!isUnderflow(text)) return ParseStatus::OutOfRange;
    out = text[0] == '-' ? -F{0} : F{0};
    return ParseStatus::Ok;
  }
  return ec == std::errc{} ? ParseStatus::Ok : ParseStatus::NotANumber;
}

template <class I>
ParseStatus parseInteger(std::string_view text, std::byte* dst) {
  text = withoutPlus(text);
  const char* end = text.data() + text.size();
  I v{};
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ptr != end || text.empty() || ec == std::errc::invalid_argument) {
    return ParseStatus::NotANumber;
  }
  if (ec == std::errc::result_out_of_range) return ParseStatus::OutOfRange;
  storeRaw(dst, v);
  return ParseStatus::Ok;
}

template <class T>
std::size_t formatWith(T v, char* dst) {
  return static_cast<std::size_t>(std::to_chars(dst, dst + kMaxNumberText, v).ptr - dst);
}

}  // namespace

ParseStatus parseDouble(std::string_view text, double& out) { return parseFloating(text, out); }

ParseStatus parseScalar(std::string_view text, ScalarType type, std::byte* dst) {
  switch (type) {
    case ScalarType::Int8: return parseInteger<std::int8_t>(text, dst);
    case ScalarType::UInt8: return parseInteger<std::uint8_t>(text, dst);
    case ScalarType::Int16: return parseInteger<std::int16_t>(text, dst);
    case ScalarType::UInt16: return parseInteger<std::uint16_t>(text, dst);
    case ScalarType::Int32: return parseInteger<std::int32_t>(text, dst);
    case ScalarType::UInt32: return parseInteger<std::uint32_t>(text, dst);
    case ScalarType::Float32: {
      float f = 0;
      const ParseStatus s = parseFloating(text, f);
      if (s == ParseStatus::Ok) storeRaw(dst, f);
      return s;
    }
    case ScalarType::Float64: {
      double d = 0;
      const ParseStatus s = parseFloating(text, d);
      if (s == ParseStatus::Ok) storeRaw(dst, d);
      return s;
    }
  }
  return ParseStatus::NotANumber;
}

std::size_t formatScalar(const std::byte* src, ScalarType type, char* dst) {
  switch (type) {
    case ScalarType::Int8: return formatWith(static_cast<int>(loadRaw<std::int8_t>(src)), dst);
    case ScalarType::UInt8: return formatWith(static_cast<unsigned>(loadRaw<std::uint8_t>(src)), dst);
    case ScalarType::Int16: return formatWith(loadRaw<std::int16_t>(src), dst);
    case ScalarType::UInt16: return formatWith(loadRaw<std::uint16_t>(src), dst);
    case ScalarType::Int32: return formatWith(loadRaw<std::int32_t>(src), dst);
    case ScalarType::UInt32: return formatWith(loadRaw<std::uint32_t>(src), dst);
    case ScalarType::Float32: return formatWith(loadRaw<float>(src), dst);
    case ScalarType::Float64: return formatWith(loadRaw<double>(src), dst);
  }
  return 0;
}

bool printsAsFloat(double v) {
  const auto f = static_cast<float>(v);
  if (!std::isfinite(f)) return false;
  char text[kMaxNumberText];
  const std::size_t n = formatWith(f, text);
  double back = 0;
  std::from_chars(text, text + n, back);
  return back == v;
}

std::size_t formatDouble(double v, bool asFloat, char* dst) {
  return asFloat ? formatWith(static_cast<float>(v), dst) : formatWith(v, dst);
}

}  // namespace vkrot::io::detail
