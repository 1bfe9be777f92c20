// Internal: small text helpers for messages and line scanning.
#pragma once

#include <string>
#include <string_view>

namespace vkrot::io::detail {

// `text` in double quotes for a message: at most 40 characters, control bytes as \xNN.
std::string quoted(std::string_view text);

// `text` without leading and trailing spaces, tabs and carriage returns.
std::string_view stripSpaces(std::string_view text);

}  // namespace vkrot::io::detail
