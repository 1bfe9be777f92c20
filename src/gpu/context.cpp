#include "gpu/context.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <sstream>
#include <string_view>
#include <vector>

#include "gpu/external_context.hpp"
#include "gpu/vk_error.hpp"
#include "vkrot/error.hpp"

namespace vkrot::gpu {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kInstallHint =
    "install a Vulkan driver (on Debian/Ubuntu: apt-get install mesa-vulkan-drivers for the "
    "lavapipe software device), or use a CPU backend";

vk::raii::Context loadContext() {
  try {
    return vk::raii::Context();
  } catch (const std::exception& e) {
    throw Error(Error::Kind::NoDevice,
                std::string("cannot load the Vulkan loader library (libvulkan.so.1): ") +
                    e.what() + "; install it (apt-get install libvulkan1) or use a CPU backend");
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string typeName(vk::PhysicalDeviceType type) {
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return "discrete GPU";
    case vk::PhysicalDeviceType::eIntegratedGpu: return "integrated GPU";
    case vk::PhysicalDeviceType::eVirtualGpu: return "virtual GPU";
    case vk::PhysicalDeviceType::eCpu: return "CPU";
    default: return "other";
  }
}

// Lower is better: discrete GPU, then integrated, then anything else (lavapipe is a CPU device).
int typeRank(vk::PhysicalDeviceType type) {
  switch (type) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return 0;
    case vk::PhysicalDeviceType::eIntegratedGpu: return 1;
    case vk::PhysicalDeviceType::eVirtualGpu: return 2;
    case vk::PhysicalDeviceType::eCpu: return 3;
    default: return 4;
  }
}

std::optional<std::uint32_t> computeQueueFamily(const vk::raii::PhysicalDevice& pd) {
  auto families = pd.getQueueFamilyProperties();
  // A compute-only family first (dedicated compute queues on GPUs), else any with compute.
  for (std::uint32_t i = 0; i < families.size(); ++i) {
    const auto flags = families[i].queueFlags;
    if ((flags & vk::QueueFlagBits::eCompute) && !(flags & vk::QueueFlagBits::eGraphics)) return i;
  }
  for (std::uint32_t i = 0; i < families.size(); ++i) {
    if (families[i].queueFlags & vk::QueueFlagBits::eCompute) return i;
  }
  return std::nullopt;
}

}  // namespace

DeviceInfo describeDevice(const vk::raii::PhysicalDevice& pd, std::uint32_t index) {
  auto chain = pd.getProperties2<vk::PhysicalDeviceProperties2, vk::PhysicalDeviceDriverProperties,
                                 vk::PhysicalDeviceSubgroupProperties>();
  const auto& props = chain.get<vk::PhysicalDeviceProperties2>().properties;
  const auto& driver = chain.get<vk::PhysicalDeviceDriverProperties>();
  DeviceInfo info;
  info.index = index;
  info.name = props.deviceName.data();
  info.type = typeName(props.deviceType);
  info.driver = std::string(driver.driverName.data());
  if (driver.driverInfo[0] != '\0') info.driver += std::string(", ") + driver.driverInfo.data();
  info.apiVersion = props.apiVersion;
  info.maxStorageBufferRange = props.limits.maxStorageBufferRange;
  info.maxWorkGroupCount = props.limits.maxComputeWorkGroupCount[0];
  info.maxWorkGroupInvocations = props.limits.maxComputeWorkGroupInvocations;
  info.subgroupSize = chain.get<vk::PhysicalDeviceSubgroupProperties>().subgroupSize;
  const auto memory = pd.getMemoryProperties();
  for (std::uint32_t h = 0; h < memory.memoryHeapCount; ++h) {
    if (memory.memoryHeaps[h].flags & vk::MemoryHeapFlagBits::eDeviceLocal) {
      info.deviceLocalBytes = std::max<std::uint64_t>(info.deviceLocalBytes, memory.memoryHeaps[h].size);
    }
  }
  if (props.apiVersion < VK_API_VERSION_1_1) {
    info.rejected = "supports Vulkan " + apiVersionString(props.apiVersion) + ", vkrot needs 1.1";
  } else if (!computeQueueFamily(pd)) {
    info.rejected = "has no compute queue";
  } else if (info.maxWorkGroupInvocations < 64) {
    info.rejected = "allows fewer than 64 invocations per workgroup";
  }
  info.usable = info.rejected.empty();
  return info;
}

namespace {

vk::raii::Instance createInstance(const vk::raii::Context& context, bool validation,
                                  const vk::DebugUtilsMessengerCreateInfoEXT* messengerInfo) {
  if (context.enumerateInstanceVersion() < VK_API_VERSION_1_1) {
    throw Error(Error::Kind::NoDevice,
                "the Vulkan loader supports only Vulkan " +
                    apiVersionString(context.enumerateInstanceVersion()) + "; vkrot needs 1.1");
  }
  vk::ApplicationInfo app("vkrot", 1, "vkrot", 1, VK_API_VERSION_1_1);
  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  if (validation) {
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  vk::InstanceCreateInfo info({}, &app, layers, extensions);
  if (messengerInfo) info.pNext = messengerInfo;  // also reports instance creation itself
  try {
    return vk::raii::Instance(context, info);
  } catch (const vk::SystemError& e) {
    const auto result = static_cast<vk::Result>(e.code().value());
    if (result == vk::Result::eErrorIncompatibleDriver) {
      throw Error(Error::Kind::NoDevice,
                  std::string("no Vulkan driver found (vkCreateInstance returned "
                              "VK_ERROR_INCOMPATIBLE_DRIVER); ") + kInstallHint,
                  e.code().value());
    }
    throw Error(Error::Kind::NoDevice,
                std::string("cannot create a Vulkan instance: ") + e.what() + "; " + kInstallHint,
                e.code().value());
  }
}

// Parses a selector that is all digits as an index.
std::optional<std::uint32_t> selectorIndex(const std::string& selector) {
  std::uint32_t value = 0;
  auto [end, ec] = std::from_chars(selector.data(), selector.data() + selector.size(), value);
  if (ec != std::errc() || end != selector.data() + selector.size()) return std::nullopt;
  return value;
}

// The index of the device `selector` picks among `devices`, or an explanation why none.
std::optional<std::uint32_t> choose(const std::vector<DeviceInfo>& devices,
                                    const std::vector<vk::PhysicalDeviceType>& types,
                                    const std::string& selector, std::string* why) {
  if (devices.empty()) {
    if (why) *why = std::string("the Vulkan loader found no device; ") + kInstallHint;
    return std::nullopt;
  }
  auto listing = [&] {
    std::ostringstream out;
    for (const auto& d : devices) out << "\n  " << d.index << ": " << d.name << " (" << d.type << ")";
    return out.str();
  };
  if (!selector.empty()) {
    std::optional<std::uint32_t> match;
    if (auto index = selectorIndex(selector)) {
      if (*index < devices.size()) match = *index;
    } else {
      const auto needle = lower(selector);
      for (const auto& d : devices) {
        if (lower(d.name).find(needle) != std::string::npos) {
          match = d.index;
          break;
        }
      }
    }
    if (!match) {
      if (why) *why = "no Vulkan device matches '" + selector + "' (an index or part of a name); the devices are:" + listing();
      return std::nullopt;
    }
    if (!devices[*match].usable) {
      if (why) *why = "Vulkan device '" + devices[*match].name + "' cannot be used: it " + devices[*match].rejected;
      return std::nullopt;
    }
    return match;
  }
  std::optional<std::uint32_t> best;
  for (const auto& d : devices) {
    if (!d.usable) continue;
    if (!best || typeRank(types[d.index]) < typeRank(types[*best])) best = d.index;
  }
  if (!best && why) {
    std::ostringstream out;
    out << "no usable Vulkan device:";
    for (const auto& d : devices) out << "\n  " << d.index << ": " << d.name << " " << d.rejected;
    *why = out.str();
  }
  return best;
}

// Whether buffers can be bound to imported host memory (VK_EXT_external_memory_host) with the
// usage vkrot gives every buffer.
bool hostImportUsable(const vk::raii::PhysicalDevice& pd) {
  bool listed = false;
  for (const auto& e : pd.enumerateDeviceExtensionProperties()) {
    if (std::string_view(e.extensionName.data()) == VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME) listed = true;
  }
  if (!listed) return false;
  const auto properties = pd.getExternalBufferProperties(vk::PhysicalDeviceExternalBufferInfo(
      {}, kBufferUsage, vk::ExternalMemoryHandleTypeFlagBits::eHostAllocationEXT));
  return bool(properties.externalMemoryProperties.externalMemoryFeatures &
              vk::ExternalMemoryFeatureFlagBits::eImportable);
}

}  // namespace

bool validationLayerAvailable() {
  try {
    vk::raii::Context context;
    for (const auto& layer : context.enumerateInstanceLayerProperties()) {
      if (std::string_view(layer.layerName.data()) == kValidationLayer) return true;
    }
  } catch (const std::exception&) {
  }
  return false;
}

namespace {

struct Messenger {
  std::function<void(const ValidationMessage&)> callback;

  static VKAPI_ATTR VkBool32 VKAPI_CALL onMessage(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    ValidationMessage message;
    message.severity = severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT
                           ? ValidationMessage::Severity::Error
                       : severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT
                           ? ValidationMessage::Severity::Warning
                           : ValidationMessage::Severity::Info;
    message.text = data && data->pMessage ? data->pMessage : "(no message)";
    static_cast<Messenger*>(user)->callback(message);
    return VK_FALSE;  // never abort the call: vkrot reports, the caller decides
  }
};

}  // namespace

// Members in creation order, destroyed in reverse.
struct Enumeration::State {
  std::unique_ptr<Messenger> messengerState = std::make_unique<Messenger>();
  vk::raii::Context context = loadContext();
  vk::raii::Instance instance{nullptr};
  vk::raii::DebugUtilsMessengerEXT messenger{nullptr};
  vk::raii::PhysicalDevices physical{nullptr};
  std::vector<DeviceInfo> devices;
  std::vector<vk::PhysicalDeviceType> types;
  bool validation = false;
};

Enumeration::Enumeration(const ContextOptions& options) : state_(std::make_unique<State>()) {
  auto& s = *state_;
  translateVulkanErrors("enumerating Vulkan devices", [&] {
    s.validation = options.validation;
    if (s.validation && !validationLayerAvailable()) {
      throw Error(Error::Kind::NoDevice,
                  "validation was requested but VK_LAYER_KHRONOS_validation is not installed "
                  "(apt-get install vulkan-validationlayers)");
    }
    s.messengerState->callback = options.onValidationMessage;
    if (!s.messengerState->callback) {
      s.messengerState->callback = [](const ValidationMessage& m) {
        std::fprintf(stderr, "vkrot: validation %s: %s\n",
                     m.severity == ValidationMessage::Severity::Error ? "error" : "warning",
                     m.text.c_str());
      };
    }
    vk::DebugUtilsMessengerCreateInfoEXT messengerInfo(
        {},
        vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning |
            vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
        vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral |
            vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
            vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
        &Messenger::onMessage, s.messengerState.get());
    s.instance = createInstance(s.context, s.validation, s.validation ? &messengerInfo : nullptr);
    if (s.validation) s.messenger = vk::raii::DebugUtilsMessengerEXT(s.instance, messengerInfo);
    s.physical = vk::raii::PhysicalDevices(s.instance);
    for (std::uint32_t i = 0; i < s.physical.size(); ++i) {
      s.devices.push_back(describeDevice(s.physical[i], i));
      s.types.push_back(s.physical[i].getProperties().deviceType);
    }
  });
}

Enumeration::~Enumeration() = default;

bool Enumeration::validation() const { return state_->validation; }

void Enumeration::setValidationCallback(std::function<void(const ValidationMessage&)> callback) {
  if (callback) state_->messengerState->callback = std::move(callback);
}

std::vector<DeviceInfo> Enumeration::devices(const std::string& selector) const {
  auto devices = state_->devices;
  if (auto chosen = choose(devices, state_->types, selector, nullptr)) devices[*chosen].chosen = true;
  return devices;
}

std::vector<DeviceInfo> listDevices(const std::string& selector) {
  return Enumeration(ContextOptions{}).devices(selector);
}

Context::Context(const ContextOptions& options)
    : Context(options, options.external ? nullptr : std::make_unique<Enumeration>(options)) {}

Context::Context(const ContextOptions& options, std::unique_ptr<Enumeration> enumeration)
    : instance_(std::move(enumeration)) {
  if (options.external) {
    instance_.reset();
    adopt(*options.external);
    return;
  }
  if (instance_->validation() != options.validation) instance_ = std::make_unique<Enumeration>(options);
  translateVulkanErrors("creating the Vulkan device", [&] { open(options); });
}

void Context::open(const ContextOptions& options) {
  auto& s = *instance_->state_;
  validation_ = s.validation;
  std::string why;
  auto chosen = choose(s.devices, s.types, options.device, &why);
  if (!chosen) throw Error(Error::Kind::NoDevice, why);
  physicalDevice_ = std::move(s.physical[*chosen]);
  info_ = s.devices[*chosen];
  info_.chosen = true;
  properties_ = physicalDevice_.getProperties();
  limits_ = properties_.limits;
  queueFamily_ = *computeQueueFamily(physicalDevice_);

  // Optional capabilities, enabled only where the device offers them: 64-bit integers (the
  // CPU-device kernels store u64vec4) and importing host memory (zero-copy calls).
  std::vector<const char*> extensions;
  vk::PhysicalDeviceFeatures features;
  shaderInt64_ = physicalDevice_.getFeatures().shaderInt64;
  features.shaderInt64 = shaderInt64_;
  if (hostImportUsable(physicalDevice_)) {
    extensions.push_back(VK_EXT_EXTERNAL_MEMORY_HOST_EXTENSION_NAME);
    auto chain = physicalDevice_.getProperties2<vk::PhysicalDeviceProperties2,
                                                vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>();
    hostImportAlignment_ =
        chain.get<vk::PhysicalDeviceExternalMemoryHostPropertiesEXT>().minImportedHostPointerAlignment;
  }

  const float priority = 1.0f;
  vk::DeviceQueueCreateInfo queueInfo({}, queueFamily_, 1, &priority);
  vk::DeviceCreateInfo deviceInfo({}, queueInfo, {}, extensions, &features);
  device_ = vk::raii::Device(physicalDevice_, deviceInfo);
  queue_ = device_.getQueue(queueFamily_, 0);
}


}  // namespace vkrot::gpu

namespace vkrot {
std::string apiVersionString(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}
}  // namespace vkrot
