#include "gpu/vk_error.hpp"

#include <array>
#include <atomic>
#include <cctype>
#include <mutex>
#include <optional>

namespace vkrot::gpu {
namespace {
std::mutex gFaultsMutex;
std::array<std::optional<vk::Result>, static_cast<std::size_t>(FaultPoint::kCount)> gFaults;
std::atomic<bool> gAnyFault{false};
}

// "ErrorOutOfDeviceMemory" -> "VK_ERROR_OUT_OF_DEVICE_MEMORY", the spelling users search for.
std::string resultName(vk::Result result) {
  std::string name = "VK";
  for (char c : vk::to_string(result)) {
    if (std::isupper(static_cast<unsigned char>(c))) name += '_';
    name += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  }
  return name;
}

std::string describeFailure(const std::string& what, vk::Result result) {
  std::string text = what + " failed: " + resultName(result);
  switch (result) {
    case vk::Result::eErrorOutOfDeviceMemory:
    case vk::Result::eErrorOutOfHostMemory:
      text += " (out of memory: process the data in smaller calls)";
      break;
    case vk::Result::eErrorDeviceLost:
      text += " (the device was lost, e.g. a driver reset or timeout; create a new Engine)";
      break;
    default:
      break;
  }
  return text;
}

namespace testing {
void injectFault(FaultPoint point, vk::Result result) {
  std::lock_guard lock(gFaultsMutex);
  gFaults[static_cast<std::size_t>(point)] = result;
  gAnyFault = true;
}
void clearFaults() {
  std::lock_guard lock(gFaultsMutex);
  gFaults.fill(std::nullopt);
  gAnyFault = false;
}
}  // namespace testing

void checkFault(FaultPoint point) {
  if (!gAnyFault.load(std::memory_order_relaxed)) return;
  std::lock_guard lock(gFaultsMutex);
  auto& fault = gFaults[static_cast<std::size_t>(point)];
  if (!fault) return;
  const vk::Result result = *fault;
  fault.reset();
  throw vk::SystemError(vk::make_error_code(result), "injected fault");
}

}  // namespace vkrot::gpu
