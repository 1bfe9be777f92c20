// The one way the engine's calls reject a bad argument.
#pragma once

#include <string>

namespace vkrot::engine {

// Throws Error(InvalidArgument) with `message` (which names the call and the argument).
[[noreturn]] void reject(const std::string& message);

}  // namespace vkrot::engine
