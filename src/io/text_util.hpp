// Internal: small text helpers for messages and line scanning.
#pragma once

#include <string>
#include <string_view>

namespace vkrot::io::detail {

// `text` in double quotes for a message: at most 40 characters, control bytes as \xNN.
std::string quoted(std::string_view text);

// `text` without leading and trailing spaces, tabs and carriage returns.
std::string_view stripSpaces(std::string_view text);

// The number of line ends in `text`: each "\n", and each "\r" not followed by "\n" (a lone CR,
// as old Mac tools end lines; "\r\n" is one line end).
std::size_t countLineEnds(std::string_view text);

}  // namespace vkrot::io::detail
