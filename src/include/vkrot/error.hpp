// vkrot's one exception type.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

// What went wrong, in a sentence a user can act on. Thrown by every vkrot function that fails;
// nothing else escapes the library (std::bad_alloc aside).
class Error : public std::runtime_error {
 public:
  enum class Kind {
    InvalidArgument,  // a caller's value was rejected before any work was done
    NoDevice,         // no usable Vulkan driver or device
    Vulkan,           // a Vulkan call failed; vkResult() says how
    Input,            // malformed input data (files, text)
    Io,               // reading or writing a file failed
  };

  Error(Kind kind, const std::string& message, std::int32_t vkResult = 0)
      : std::runtime_error(message), kind_(kind), vkResult_(vkResult) {}

  Kind kind() const noexcept { return kind_; }
  // The VkResult of the failing call for Kind::Vulkan / Kind::NoDevice, else 0 (VK_SUCCESS).
  std::int32_t vkResult() const noexcept { return vkResult_; }

 private:
  Kind kind_;
  std::int32_t vkResult_;
};

}  // namespace vkrot

VKROT_API_END
