// The vkrot tool's text formats: rows of numbers, one row per line, read fast and written so that
// every float32 round-trips.
//
// Input: numbers separated by spaces, tabs and/or one comma ("1 2 3", "1,2,3", "1, 2,\t3");
// blank lines and lines whose first non-blank character is '#' are skipped; LF or CRLF line
// endings. Numbers are decimal (std::from_chars' general format, an optional leading '+');
// NaN, Inf and magnitudes above FLT_MAX are rejected, magnitudes below the smallest denormal
// round to a signed zero. Output: the shortest decimal form that reads back as the same float
// (std::to_chars), separated by one space, LF line endings.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

namespace vkrot::cli {

// How one token read as a number.
enum class NumberStatus {
  Ok,
  NotANumber,  // does not start like a number ("abc", "#")
  Malformed,   // a number followed by junk ("1.5x", "1e", "0x10")
  OutOfRange,  // finite but beyond the type's range (1e39 for float)
  NotFinite,   // "nan", "inf", "infinity"
};

// Parse a whole token as float / double. `out` is set only for Ok. Underflow is Ok (rounds to a
// denormal or a signed zero, as the decimal value does).
NumberStatus parseFloat(std::string_view token, float& out);
NumberStatus parseDouble(std::string_view token, double& out);

// A short, printable rendering of a token for messages: quoted, non-printable bytes as \xNN,
// long tokens cut with "...".
std::string quoteToken(std::string_view token);

// Reads rows of a fixed number of numbers from text, line by line.
// Errors throw vkrot::Error(Kind::Input) with "SOURCE:LINE: ..." (plus ":COLUMN" where a token
// is at fault), e.g. "points.xyz:17: expected 3 numbers (x y z), found 2".
class RowReader {
 public:
  // `columns`: numbers per row; `layout`: their names for messages, e.g. "x y z".
  RowReader(std::string_view text, std::string_view source, std::size_t columns,
            std::string_view layout);

  // Parses the next data line into values (values.size() == columns). False at the end.
  bool next(std::span<float> values);
  // Line number (1-based) of the row `next` returned last.
  std::size_t line() const { return line_; }
  // An upper bound on the number of rows left (counts line breaks), for reserving.
  std::size_t maxRows() const;

 private:
  [[noreturn]] void fail(std::size_t column, const std::string& what) const;

  std::string_view text_;
  std::string_view source_;
  std::size_t columns_;
  std::string_view layout_;
  std::size_t pos_ = 0;   // start of the next line
  std::size_t line_ = 0;  // number of the line last read
};

// The number of '\n' in s (fast: for reserving before parsing).
std::size_t countLineBreaks(std::string_view s);

// Points "x y z", one per line (a RowReader of 3 columns).
std::vector<glm::vec3> parsePoints(std::string_view text, std::string_view source);

// Line number of data row `row` (0-based) in text, as RowReader counts; 0 if there is none.
// Parses nothing: for messages about a row found bad after parsing.
std::size_t lineOfRow(std::string_view text, std::size_t row);

// Room formatFloat may need (the longest shortest form, "-1.17549435e-38", has 15 characters).
inline constexpr std::size_t kMaxFloatChars = 24;
// Writes the shortest decimal form of v that reads back as v (std::to_chars); returns the end.
// "-0" for negative zero; "nan"/"inf"/"-inf" for non-finite values.
char* formatFloat(char* first, float v);

}  // namespace vkrot::cli
