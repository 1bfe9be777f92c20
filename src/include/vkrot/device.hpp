// What vkrot reports about Vulkan devices and validation messages.
#pragma once

#include <cstdint>
#include <string>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

// A Vulkan physical device as vkrot sees it.
struct DeviceInfo {
  std::uint32_t index = 0;       // position in vkEnumeratePhysicalDevices order
  std::string name;              // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string type;              // "discrete GPU", "integrated GPU", "virtual GPU", "CPU", "other"
  std::string driver;            // driver name and info, e.g. "llvmpipe, Mesa 22.3.6 (LLVM 15.0.6)"
  std::uint32_t apiVersion = 0;  // VK_MAKE_API_VERSION encoding
  std::uint64_t maxStorageBufferRange = 0;   // bytes one storage-buffer binding may span
  std::uint32_t maxWorkGroupCount = 0;       // per dispatch, x dimension
  std::uint32_t maxWorkGroupInvocations = 0;
  std::uint32_t subgroupSize = 0;
  std::uint64_t deviceLocalBytes = 0;        // largest device-local heap
  bool usable = false;           // meets vkrot's requirements (Vulkan 1.1, a compute queue)
  std::string rejected;          // why not, when !usable
  bool chosen = false;           // the device an Engine would pick with the same selector
};

// Version string of the Vulkan API, e.g. "1.3.230".
std::string apiVersionString(std::uint32_t apiVersion);

struct ValidationMessage {
  enum class Severity { Info, Warning, Error } severity = Severity::Warning;
  std::string text;
};

}  // namespace vkrot

VKROT_API_END
