#include "text_format.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <system_error>

#include "vkrot/error.hpp"

namespace vkrot::cli {
namespace {

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}
bool isSeparator(char c) {
  return isBlank(c) || c == ',';
}

// Whether a finite decimal that from_chars reported out of range is too large (true) or too
// small (false) for T. strtod tells the two apart: ±HUGE_VAL on overflow, a tiny value or zero
// on underflow.
bool overflows(std::string_view token) {
  const std::string copy(token);
  errno = 0;
  const double d = std::strtod(copy.c_str(), nullptr);
  return std::fabs(d) >= 1.0;
}

template <class T>
NumberStatus parseNumber(std::string_view token, T& out) {
  std::string_view s = token;
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (s.empty() || s.front() == '-' || s.front() == '+') return NumberStatus::Malformed;
  }
  T value{};
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec == std::errc::invalid_argument) return NumberStatus::NotANumber;
  if (ptr != s.data() + s.size()) return NumberStatus::Malformed;
  if (ec == std::errc::result_out_of_range) {
    if (overflows(s)) return NumberStatus::OutOfRange;
    // The decimal is below half the smallest denormal: it rounds to zero of its sign.
    out = s.front() == '-' ? -T(0) : T(0);
    return NumberStatus::Ok;
  }
  if (!std::isfinite(value)) return NumberStatus::NotFinite;
  out = value;
  return NumberStatus::Ok;
}

// Skips blank and comment lines: whether `line` holds data.
bool isDataLine(std::string_view line) {
  const auto first = std::find_if_not(line.begin(), line.end(), isBlank);
  return first != line.end() && *first != '#';
}

// The line starting at pos (without its '\n') and the position after it.
std::string_view lineAt(std::string_view text, std::size_t pos, std::size_t& next) {
  const void* nl = std::memchr(text.data() + pos, '\n', text.size() - pos);
  const std::size_t end =
      nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) : text.size();
  next = nl ? end + 1 : end;
  return text.substr(pos, end - pos);
}

}  // namespace

NumberStatus parseFloat(std::string_view token, float& out) {
  return parseNumber(token, out);
}
NumberStatus parseDouble(std::string_view token, double& out) {
  return parseNumber(token, out);
}

std::string quoteToken(std::string_view token) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (token.size() > kMaxShown) out += "...";
  out += '\'';
  return out;
}

RowReader::RowReader(std::string_view text, std::string_view source, std::size_t columns,
                     std::string_view layout)
    : text_(text), source_(source), columns_(columns), layout_(layout) {}

// The number of '\n' in s, eight bytes at a time (std::count is a byte loop at -O2). A byte of
// t = w ^ 0x0a.. is zero exactly where w has '\n'; ~(((t & 0x7f..) + 0x7f..) | t | 0x7f..) sets
// the high bit of exactly those bytes. The flags are summed per byte lane, at most 255 words
// at a time so that no lane overflows.
std::size_t countLineBreaks(std::string_view s) {
  constexpr std::uint64_t kLow7 = 0x7f7f7f7f7f7f7f7fULL;
  constexpr std::uint64_t kNewlines = 0x0a0a0a0a0a0a0a0aULL;
  constexpr std::uint64_t kEvenBytes = 0x00ff00ff00ff00ffULL;
  std::size_t n = 0;
  std::size_t i = 0;
  while (i + 8 <= s.size()) {
    std::uint64_t lanes = 0;
    for (int k = 0; k < 255 && i + 8 <= s.size(); ++k, i += 8) {
      std::uint64_t w;
      std::memcpy(&w, s.data() + i, 8);
      const std::uint64_t t = w ^ kNewlines;
      lanes += (~(((t & kLow7) + kLow7) | t | kLow7)) >> 7;
    }
    const std::uint64_t pairs = (lanes & kEvenBytes) + ((lanes >> 8) & kEvenBytes);
    n += static_cast<std::size_t>((pairs * 0x0001000100010001ULL) >> 48);
  }
  for (; i < s.size(); ++i) n += s[i] == '\n';
  return n;
}

std::size_t RowReader::maxRows() const {
  return countLineBreaks(text_.substr(pos_)) + 1;
}

void RowReader::fail(std::size_t column, const std::string& what) const {
  std::string message(source_);
  message += ':' + std::to_string(line_);
  if (column) message += ':' + std::to_string(column);
  message += ": " + what;
  throw Error(Error::Kind::Input, message);
}

bool RowReader::next(std::span<float> values) {
  while (pos_ < text_.size()) {
    std::size_t nextPos = 0;
    const std::string_view line = lineAt(text_, pos_, nextPos);
    pos_ = nextPos;
    ++line_;
    if (!isDataLine(line)) continue;

    std::size_t count = 0;
    bool wantNumber = true;  // after the start of the line or a comma
    std::size_t commaColumn = 0;
    for (std::size_t i = 0; i < line.size();) {
      const char c = line[i];
      if (isBlank(c)) {
        ++i;
        continue;
      }
      if (c == ',') {
        if (wantNumber) fail(i + 1, "unexpected ',' (an empty field)");
        wantNumber = true;
        commaColumn = i + 1;
        ++i;
        continue;
      }
      float scratch = 0;
      float& value = count < values.size() ? values[count] : scratch;
      // Fast path: a plain finite number ending at a separator, scanned once. Anything else
      // ('+', underflow, junk, NaN) goes through parseFloat on the whole token, which decides.
      const char* first = line.data() + i;
      const char* last = line.data() + line.size();
      const auto [ptr, ec] = std::from_chars(first, last, value);
      if (ec == std::errc() && (ptr == last || isSeparator(*ptr)) && std::isfinite(value)) {
        ++count;
        wantNumber = false;
        i = static_cast<std::size_t>(ptr - line.data());
        continue;
      }
      std::size_t end = i;
      while (end < line.size() && !isSeparator(line[end])) ++end;
      const std::string_view token = line.substr(i, end - i);
      switch (parseFloat(token, value)) {
        case NumberStatus::Ok: break;
        case NumberStatus::NotANumber: fail(i + 1, "expected a number, found " + quoteToken(token));
        case NumberStatus::Malformed: fail(i + 1, "malformed number " + quoteToken(token));
        case NumberStatus::OutOfRange:
          fail(i + 1, "number " + quoteToken(token) +
                          " is out of float range (magnitude above 3.4028235e38)");
        case NumberStatus::NotFinite: fail(i + 1, quoteToken(token) + " is not a finite number");
      }
      ++count;
      wantNumber = false;
      i = end;
    }
    if (wantNumber) fail(commaColumn, "unexpected ',' at the end of the line");
    if (count != columns_) {
      fail(0, "expected " + std::to_string(columns_) + " numbers (" + std::string(layout_) +
                  "), found " + std::to_string(count));
    }
    return true;
  }
  return false;
}

std::vector<glm::vec3> parsePoints(std::string_view text, std::string_view source) {
  RowReader reader(text, source, 3, "x y z");
  std::vector<glm::vec3> points;
  points.reserve(reader.maxRows());
  float v[3];
  while (reader.next(v)) points.emplace_back(v[0], v[1], v[2]);
  return points;
}

std::size_t lineOfRow(std::string_view text, std::size_t row) {
  std::size_t pos = 0;
  std::size_t line = 0;
  std::size_t rows = 0;
  while (pos < text.size()) {
    std::size_t nextPos = 0;
    const std::string_view l = lineAt(text, pos, nextPos);
    pos = nextPos;
    ++line;
    if (isDataLine(l) && rows++ == row) return line;
  }
  return 0;
}

char* formatFloat(char* first, float v) {
  return std::to_chars(first, first + kMaxFloatChars, v).ptr;
}

}  // namespace vkrot::cli
