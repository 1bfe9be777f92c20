// Turning Vulkan failures into vkrot::Error, and injecting them in tests (lavapipe hardly ever
// runs out of memory and cannot lose its device, so those paths are exercised by injection).
#pragma once

#include <concepts>
#include <string>
#include <utility>

#include <vulkan/vulkan_raii.hpp>

#include "vkrot/error.hpp"

namespace vkrot::gpu {

// Sentence for a failed Vulkan step: "<what> failed: VK_ERROR_... (<advice>)".
std::string describeFailure(const std::string& what, vk::Result result);

// Runs fn; a vk::SystemError escaping it becomes Error(Kind::Vulkan) naming `what` and the
// VkResult. vkrot::Error passes through unchanged.
template <class Fn>
decltype(auto) translateVulkanErrors(const std::string& what, Fn&& fn) {
  try {
    return std::forward<Fn>(fn)();
  } catch (const vk::SystemError& e) {
    const auto result = static_cast<vk::Result>(e.code().value());
    throw Error(Error::Kind::Vulkan, describeFailure(what, result), e.code().value());
  }
}

// The same, with `what` a callable giving the description, built only when something failed
// (so that a successful call allocates no string).
template <class What, class Fn>
  requires std::invocable<What&>
decltype(auto) translateVulkanErrors(What&& what, Fn&& fn) {
  try {
    return std::forward<Fn>(fn)();
  } catch (const vk::SystemError& e) {
    const auto result = static_cast<vk::Result>(e.code().value());
    throw Error(Error::Kind::Vulkan, describeFailure(what(), result), e.code().value());
  }
}

// Where a failure can be injected.
enum class FaultPoint { AllocateMemory, Submit, Wait, kCount };

namespace testing {
// The next time `point` is reached, it fails with `result` (once). Thread-safe; tests only.
void injectFault(FaultPoint point, vk::Result result);
void clearFaults();
}  // namespace testing

// Throws vk::SystemError when a fault was injected at `point` (and clears it).
void checkFault(FaultPoint point);

}  // namespace vkrot::gpu
