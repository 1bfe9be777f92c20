// A Context on a device the caller made (vkrot::ExternalDevice): the caller's instance, physical
// device, device and queue are held by vk::raii wrappers, so that the rest of vkrot uses them as
// it uses its own, but they are borrowed: ~Context release()s them, never destroys them.
#pragma once

#include <vulkan/vulkan_raii.hpp>

#include "vkrot/external.hpp"

namespace vkrot::gpu {

// The caller's loader entry point and instance (members in creation order).
struct BorrowedInstance {
  explicit BorrowedInstance(const ExternalDevice& external);
  ~BorrowedInstance();
  BorrowedInstance(const BorrowedInstance&) = delete;
  BorrowedInstance& operator=(const BorrowedInstance&) = delete;

  vk::raii::Context loader;
  vk::raii::Instance instance{nullptr};
};

}  // namespace vkrot::gpu
