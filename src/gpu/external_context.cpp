#include "gpu/external_context.hpp"

#include <string>

#include "gpu/context.hpp"
#include "gpu/vk_error.hpp"
#include "vkrot/error.hpp"

namespace vkrot::gpu {
namespace {

[[noreturn]] void reject(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, "ExternalDevice: " + message);
}

vk::raii::Context makeLoader(PFN_vkGetInstanceProcAddr getInstanceProcAddr) {
  try {
    vk::raii::Context context;
    if (getInstanceProcAddr) {
      // Vulkan-Hpp built with its dynamic loader (as here) has no Context(getInstanceProcAddr);
      // the Context's dispatcher is a plain struct of entry points it allocated itself, and the
      // instance's functions are all looked up through this one.
      const_cast<vk::raii::ContextDispatcher*>(context.getDispatcher())->vkGetInstanceProcAddr = getInstanceProcAddr;
    }
    return context;
  } catch (const std::exception& e) {
    throw Error(Error::Kind::NoDevice,
                std::string("ExternalDevice: cannot load the Vulkan loader library (libvulkan.so.1): ") + e.what());
  }
}

}  // namespace

BorrowedInstance::BorrowedInstance(const ExternalDevice& external)
    : loader(makeLoader(external.getInstanceProcAddr)),
      instance(loader, external.instance) {}

// The caller's instance: released, not destroyed.
BorrowedInstance::~BorrowedInstance() { (void)instance.release(); }

void Context::adopt(const ExternalDevice& external) {
  if (!external.instance) reject("instance is VK_NULL_HANDLE");
  if (!external.physicalDevice) reject("physicalDevice is VK_NULL_HANDLE");
  if (!external.device) reject("device is VK_NULL_HANDLE");
  borrowed_ = std::make_unique<BorrowedInstance>(external);
  physicalDevice_ = vk::raii::PhysicalDevice(borrowed_->instance, external.physicalDevice);
  // Core 1.1 entry points are loaded only for an instance made for 1.1 or later.
  if (!physicalDevice_.getDispatcher()->vkGetPhysicalDeviceProperties2) {
    throw Error(Error::Kind::NoDevice,
                "ExternalDevice: the instance was created for Vulkan 1.0; vkrot needs "
                "VkApplicationInfo::apiVersion 1.1 or later");
  }
  std::uint32_t index = 0;
  const auto all = borrowed_->instance.enumeratePhysicalDevices();
  for (std::uint32_t i = 0; i < all.size(); ++i) {
    if (static_cast<VkPhysicalDevice>(*all[i]) == external.physicalDevice) index = i;
  }
  info_ = describeDevice(physicalDevice_, index);
  info_.chosen = true;
  const auto families = physicalDevice_.getQueueFamilyProperties();
  if (external.queueFamily >= families.size()) {
    reject("queueFamily " + std::to_string(external.queueFamily) + " does not exist: '" + info_.name +
           "' has " + std::to_string(families.size()) + " queue families");
  }
  const auto& family = families[external.queueFamily];
  if (!(family.queueFlags & vk::QueueFlagBits::eCompute)) {
    reject("queue family " + std::to_string(external.queueFamily) + " of '" + info_.name +
           "' has no compute capability (VK_QUEUE_COMPUTE_BIT), which vkrot's kernels need");
  }
  if (external.queueIndex >= family.queueCount) {
    reject("queueIndex " + std::to_string(external.queueIndex) + " does not exist: queue family " +
           std::to_string(external.queueFamily) + " has " + std::to_string(family.queueCount) + " queues");
  }
  // The device-wide checks of describeDevice other than "some family has compute" (the caller's
  // family has, see above).
  if (!info_.usable && info_.rejected != "has no compute queue") {
    throw Error(Error::Kind::NoDevice, "ExternalDevice: '" + info_.name + "' cannot run vkrot: it " + info_.rejected);
  }
  info_.usable = true;
  info_.rejected.clear();
  properties_ = physicalDevice_.getProperties();
  limits_ = properties_.limits;
  queueFamily_ = external.queueFamily;
  // Nothing optional is assumed enabled: no shaderInt64 kernels, no host-memory import.
  shaderInt64_ = false;
  hostImportAlignment_ = 0;
  validation_ = false;
  callerQueueMutex_ = external.queueMutex;
  device_ = vk::raii::Device(physicalDevice_, external.device);
  queue_ = device_.getQueue(queueFamily_, external.queueIndex);
}

// A borrowed device is released, not destroyed (BorrowedInstance then releases the instance);
// vkrot's own device is destroyed by its vk::raii wrapper as usual.
Context::~Context() {
  if (borrowed_) {
    (void)queue_.release();
    (void)device_.release();
  }
}

}  // namespace vkrot::gpu
