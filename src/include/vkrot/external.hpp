// Running vkrot on the caller's own Vulkan device: the handles an Engine borrows
// (Engine(const ExternalDevice&, ...)) and the buffer ranges vkrot::Recorder records kernels over
// (vkrot/record.hpp). Plain C handles; this header includes only <vulkan/vulkan_core.h>.
#pragma once

#include <cstdint>
#include <mutex>

#include <vulkan/vulkan_core.h>

#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

// A Vulkan device the caller made and keeps. vkrot destroys none of these handles; it creates
// (and destroys) only its own objects on the device: pipelines, pipeline cache, descriptor pools,
// command pools, fences and the buffers of host-array calls.
//
// Requirements, checked when the Engine is made (Error(Kind::InvalidArgument) for handles or
// indices that are wrong, Error(Kind::NoDevice) for a device that cannot run vkrot):
//   * the instance was created with VkApplicationInfo::apiVersion 1.1 or later, and the device
//     supports Vulkan 1.1 and 64 invocations per workgroup;
//   * queueFamily has VK_QUEUE_COMPUTE_BIT and the device was created with at least
//     queueIndex + 1 queues of that family (vkrot cannot check the latter).
// vkrot needs no device feature or extension: it uses its portable kernels (never the
// shaderInt64 ones) and never imports host memory.
//
// Lifetime: every Engine, Recorder and DeviceBuffer made on the device is destroyed before the
// caller destroys the device or instance.
struct ExternalDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  std::uint32_t queueFamily = 0;
  std::uint32_t queueIndex = 0;
  // The loader entry point the instance was made with (e.g. from volk or a loader of your own);
  // nullptr: vkGetInstanceProcAddr of the system's libvulkan.so.1 (which vkrot loads either way).
  PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;
  // The Engine's host-array calls (rotate(q, points), ...) submit to the queue above:
  // vkQueueSubmit needs external synchronisation. When set, vkrot holds this mutex around each of
  // its vkQueueSubmit calls, and the caller holds it around its own uses of the queue. When
  // nullptr, the caller must not use the queue while a host-array call may be running.
  // Recorder::record never touches the queue.
  std::mutex* queueMutex = nullptr;
};

// A place in a caller's VkBuffer: `offset` bytes from its start. A buffer vkrot binds needs
// VK_BUFFER_USAGE_STORAGE_BUFFER_BIT; the offset must be a multiple of the device's
// minStorageBufferOffsetAlignment and of the element's alignment (16 bytes for xyzw points,
// quaternions and axis-angles, 4 for xyz points and floats). Ranges in different VkBuffers are
// taken to be different memory.
struct BufferRef {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;

  friend bool operator==(const BufferRef&, const BufferRef&) = default;
};

}  // namespace vkrot

VKROT_API_END
