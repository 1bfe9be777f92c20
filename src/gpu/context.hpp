// Vulkan instance, physical-device selection and logical device: the one place that decides
// which device vkrot runs on and says why the others were not taken.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "vkrot/device.hpp"
#include "vkrot/external.hpp"

namespace vkrot::gpu {

struct ContextOptions {
  // Index ("1") or case-insensitive name substring; empty: automatic. The engine resolves the
  // VKROT_DEVICE environment variable before it gets here: this layer reads no environment.
  std::string device;
  bool validation = false;
  // Receives validation messages of warning and error severity (and info when set).
  std::function<void(const ValidationMessage&)> onValidationMessage;
  // The caller's device (Engine(ExternalDevice)): borrowed, not made; `device` and `validation`
  // do not apply (the instance and its layers are the caller's). See gpu/external_context.hpp.
  std::optional<ExternalDevice> external;
};

// The usage of every buffer vkrot makes: bound as storage buffers and (CPU-device kernels) as
// uniform texel buffers, and copied to and from (staging).
inline constexpr vk::BufferUsageFlags kBufferUsage =
    vk::BufferUsageFlagBits::eStorageBuffer | vk::BufferUsageFlagBits::eUniformTexelBuffer |
    vk::BufferUsageFlagBits::eTransferSrc | vk::BufferUsageFlagBits::eTransferDst;

// A Vulkan instance with its physical devices enumerated. Enumerating devices needs an
// instance; keeping it lets the Context that follows use the very same one (Backend::Auto
// enumerates, then opens the device it chose, with one instance in all).
class Enumeration {
 public:
  // Throws Error(Kind::NoDevice) when there is no loader or driver (or validation was asked for
  // and the layer is missing).
  explicit Enumeration(const ContextOptions& options);
  ~Enumeration();
  Enumeration(const Enumeration&) = delete;
  Enumeration& operator=(const Enumeration&) = delete;

  // Every physical device, `chosen` marked per `selector` (see vkrot::listDevices).
  std::vector<DeviceInfo> devices(const std::string& selector) const;
  // Whether it was made with the validation layer (a Context needs the same).
  bool validation() const;
  // Replaces the receiver of validation messages (before any Context is made on it).
  void setValidationCallback(std::function<void(const ValidationMessage&)> callback);

 private:
  friend class Context;
  struct State;
  std::unique_ptr<State> state_;
};

// Every physical device, `chosen` marked per the selector (see vkrot::listDevices).
std::vector<DeviceInfo> listDevices(const std::string& selector);

bool validationLayerAvailable();

// What vkrot reports about a physical device, and why it cannot use it (`rejected`).
DeviceInfo describeDevice(const vk::raii::PhysicalDevice& physicalDevice, std::uint32_t index);

struct BorrowedInstance;

// Owns the instance, the optional debug messenger, the chosen device and its compute queue.
// Members are declared in creation order, so they are destroyed in reverse.
//
// On a device of the caller's (ContextOptions::external) it owns none of these: the vk::raii
// wrappers hold the caller's handles (so that vkrot's code is the same on both), and the
// destructor release()s them instead of destroying them (external_context.cpp). Every handle
// vkrot creates on that device is still owned by a vk::raii object of its own.
class Context {
 public:
  // Throws Error(Kind::NoDevice) naming the problem: no loader, no driver, no device, a selector
  // that matches nothing (listing what there is), or a device that cannot be used and why.
  explicit Context(const ContextOptions& options);
  // The same on an instance already made (its validation setting must match options').
  Context(const ContextOptions& options, std::unique_ptr<Enumeration> enumeration);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const vk::raii::Device& device() const { return device_; }
  const vk::raii::PhysicalDevice& physicalDevice() const { return physicalDevice_; }
  const vk::raii::Queue& queue() const { return queue_; }
  std::uint32_t queueFamily() const { return queueFamily_; }
  const DeviceInfo& info() const { return info_; }
  // Every device of this context's instance, `chosen` marked per `selector`.
  // (On a borrowed device: this device only.)
  std::vector<DeviceInfo> devices(const std::string& selector) const {
    return instance_ ? instance_->devices(selector) : std::vector<DeviceInfo>{info_};
  }
  const vk::PhysicalDeviceLimits& limits() const { return limits_; }
  // vendorID, deviceID, driverVersion, pipelineCacheUUID, deviceType, ...
  const vk::PhysicalDeviceProperties& properties() const { return properties_; }
  bool validationEnabled() const { return validation_; }
  // shaderInt64 is enabled (the device has it).
  bool shaderInt64() const { return shaderInt64_; }
  // VK_EXT_external_memory_host is enabled: host pointers aligned to this many bytes can be
  // imported as device memory. 0 when the device cannot.
  vk::DeviceSize hostImportAlignment() const { return hostImportAlignment_; }
  // The device is the caller's (ContextOptions::external): no handle of it is destroyed here.
  bool borrowed() const { return borrowed_ != nullptr; }
  // The caller's lock around queue submissions (ExternalDevice::queueMutex), or nullptr.
  std::mutex* callerQueueMutex() const { return callerQueueMutex_; }

 private:
  void open(const ContextOptions& options);
  void adopt(const ExternalDevice& external);  // external_context.cpp

  std::unique_ptr<Enumeration> instance_;  // loader, instance, messenger, physical devices
  std::unique_ptr<BorrowedInstance> borrowed_;  // or: the caller's loader and instance
  vk::raii::PhysicalDevice physicalDevice_{nullptr};
  std::uint32_t queueFamily_ = 0;
  vk::raii::Device device_{nullptr};
  vk::raii::Queue queue_{nullptr};
  DeviceInfo info_;
  vk::PhysicalDeviceProperties properties_;
  vk::PhysicalDeviceLimits limits_;
  bool validation_ = false;
  bool shaderInt64_ = false;
  vk::DeviceSize hostImportAlignment_ = 0;
  std::mutex* callerQueueMutex_ = nullptr;
};

}  // namespace vkrot::gpu
