// VK_LAYER_VKROT_fault: a test-only Vulkan layer that fails the k-th call of one kind, as a
// driver that ran out of memory or lost its device would, for tests/fault/vk_fault_test.cpp
// and the CLI cases there. It counts the calls of each kind it watches:
//   vkAllocateMemory, vkMapMemory, vkCreateComputePipelines, vkQueueSubmit, vkWaitForFences,
//   vkCreateBuffer
// and, when told to, makes call number k of one kind return a chosen VkResult without reaching
// the driver (vkWaitForFences does wait first, so that nothing is still running when the
// application believes the device is gone). VK_ERROR_DEVICE_LOST sticks, as on a real device:
// every later vkQueueSubmit, vkWaitForFences, vkQueueWaitIdle, vkDeviceWaitIdle and
// vkGetFenceStatus on that device returns it too (the waits after waiting for real, submits
// without submitting). Other devices, and devices created later, are not affected.
//
// It belongs closest to the application, above VK_LAYER_KHRONOS_validation
// (VK_INSTANCE_LAYERS=VK_LAYER_VKROT_fault:VK_LAYER_KHRONOS_validation): validation then sees
// what really reaches the driver, which stays consistent (no "in use" object the application
// was told is gone), and reports whatever the application does wrong after a failure (a handle
// from a failed call used, an object leaked at vkDestroyDevice). The loader, not the order of
// that list, has the last word (Vulkan loader 1.3.239 put validation below this layer in
// either order), so the tests check where validation really is with probe mode.
//
// Control, from the environment when the library is loaded (a child process such as the vkrot
// tool):
//   VKROT_VK_FAULT_CALL    the kind, e.g. vkAllocateMemory (none: count only)
//   VKROT_VK_FAULT_NTH     k >= 1
//   VKROT_VK_FAULT_RESULT  the VkResult, as a number or a name (VK_ERROR_OUT_OF_DEVICE_MEMORY,
//                          VK_ERROR_OUT_OF_HOST_MEMORY, VK_ERROR_DEVICE_LOST,
//                          VK_ERROR_MEMORY_MAP_FAILED, VK_ERROR_INITIALIZATION_FAILED)
//   VKROT_VK_FAULT_PROBE   1: probe mode (see vkrotFaultProbe)
//   VKROT_VK_FAULT_LOG     a file appended with "fault CALL K RESULT" when a call is failed
//                          and "count CALL N" for each kind when the process exits
// or, in the process that holds the layer, through the vkrotFault* functions below (find them
// with dlopen(path, RTLD_NOLOAD) and dlsym).
#include <vulkan/vk_layer.h>
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <unordered_map>

#define VKROT_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

enum Kind : int {
  kAllocateMemory,
  kMapMemory,
  kCreateComputePipelines,
  kQueueSubmit,
  kWaitForFences,
  kCreateBuffer,
  kKinds
};
constexpr const char* kKindNames[kKinds] = {"vkAllocateMemory",         "vkMapMemory",
                                            "vkCreateComputePipelines", "vkQueueSubmit",
                                            "vkWaitForFences",          "vkCreateBuffer"};

std::atomic<long> gCounts[kKinds];
std::atomic<int> gFailKind{-1};
std::atomic<long> gFailNth{0};
std::atomic<int> gFailResult{VK_ERROR_OUT_OF_DEVICE_MEMORY};
std::atomic<long> gInjected{0};
std::atomic<bool> gProbe{false};
std::string gLog;

void appendLog(const std::string& line) {
  if (gLog.empty()) return;
  if (FILE* f = std::fopen(gLog.c_str(), "a")) {
    std::fputs((line + "\n").c_str(), f);
    std::fclose(f);
  }
}

int parseResult(const char* text) {
  struct Named {
    const char* name;
    VkResult result;
  };
  static const Named kNames[] = {{"VK_ERROR_OUT_OF_HOST_MEMORY", VK_ERROR_OUT_OF_HOST_MEMORY},
                                 {"VK_ERROR_OUT_OF_DEVICE_MEMORY", VK_ERROR_OUT_OF_DEVICE_MEMORY},
                                 {"VK_ERROR_INITIALIZATION_FAILED", VK_ERROR_INITIALIZATION_FAILED},
                                 {"VK_ERROR_DEVICE_LOST", VK_ERROR_DEVICE_LOST},
                                 {"VK_ERROR_MEMORY_MAP_FAILED", VK_ERROR_MEMORY_MAP_FAILED}};
  for (const Named& n : kNames) {
    if (std::strcmp(text, n.name) == 0) return n.result;
  }
  return std::atoi(text);
}

struct FromEnvironment {
  FromEnvironment() {
    if (const char* log = std::getenv("VKROT_VK_FAULT_LOG")) gLog = log;
    const char* call = std::getenv("VKROT_VK_FAULT_CALL");
    for (int k = 0; call && k < kKinds; ++k) {
      if (std::strcmp(call, kKindNames[k]) == 0) gFailKind = k;
    }
    if (const char* nth = std::getenv("VKROT_VK_FAULT_NTH")) gFailNth = std::atol(nth);
    if (const char* result = std::getenv("VKROT_VK_FAULT_RESULT"))
      gFailResult = parseResult(result);
    if (const char* probe = std::getenv("VKROT_VK_FAULT_PROBE"))
      gProbe = std::strcmp(probe, "1") == 0;
  }
  ~FromEnvironment() {
    for (int k = 0; k < kKinds; ++k) {
      appendLog(std::string("count ") + kKindNames[k] + " " + std::to_string(gCounts[k].load()));
    }
  }
} gFromEnvironment;

// Counts a call of `kind`; the VkResult to fail it with, or VK_SUCCESS to let it through.
VkResult fault(Kind kind) {
  const long k = ++gCounts[kind];
  if (gFailKind.load() != kind || gFailNth.load() != k) return VK_SUCCESS;
  ++gInjected;
  const auto result = static_cast<VkResult>(gFailResult.load());
  appendLog(std::string("fault ") + kKindNames[kind] + " " + std::to_string(k) + " " +
            std::to_string(result));
  return result;
}

template <class T>
void* key(T handle) {
  return *reinterpret_cast<void**>(handle);
}

struct InstanceData {
  PFN_vkGetInstanceProcAddr next = nullptr;
  PFN_vkDestroyInstance destroy = nullptr;
};

struct DeviceData {
  PFN_vkGetDeviceProcAddr next = nullptr;
  PFN_vkDestroyDevice destroy = nullptr;
  PFN_vkAllocateMemory allocateMemory = nullptr;
  PFN_vkMapMemory mapMemory = nullptr;
  PFN_vkCreateComputePipelines createComputePipelines = nullptr;
  PFN_vkQueueSubmit queueSubmit = nullptr;
  PFN_vkWaitForFences waitForFences = nullptr;
  PFN_vkCreateBuffer createBuffer = nullptr;
  PFN_vkDestroyBuffer destroyBuffer = nullptr;
  PFN_vkQueueWaitIdle queueWaitIdle = nullptr;
  PFN_vkDeviceWaitIdle deviceWaitIdle = nullptr;
  PFN_vkGetFenceStatus getFenceStatus = nullptr;
  std::atomic<bool> lost{false};
};

std::mutex gMutex;
std::unordered_map<void*, InstanceData> gInstances;
std::unordered_map<void*, DeviceData*> gDevices;

InstanceData instanceData(void* k) {
  std::lock_guard lock(gMutex);
  return gInstances.at(k);
}
DeviceData& deviceData(void* k) {
  std::lock_guard lock(gMutex);
  return *gDevices.at(k);
}

// ---- instance

VKAPI_ATTR VkResult VKAPI_CALL CreateInstance(const VkInstanceCreateInfo* info,
                                              const VkAllocationCallbacks* allocator,
                                              VkInstance* instance) {
  auto* chain = static_cast<VkLayerInstanceCreateInfo*>(const_cast<void*>(info->pNext));
  while (chain && !(chain->sType == VK_STRUCTURE_TYPE_LOADER_INSTANCE_CREATE_INFO &&
                    chain->function == VK_LAYER_LINK_INFO)) {
    chain = static_cast<VkLayerInstanceCreateInfo*>(const_cast<void*>(chain->pNext));
  }
  if (!chain) return VK_ERROR_INITIALIZATION_FAILED;
  const PFN_vkGetInstanceProcAddr next = chain->u.pLayerInfo->pfnNextGetInstanceProcAddr;
  chain->u.pLayerInfo = chain->u.pLayerInfo->pNext;
  const auto create =
      reinterpret_cast<PFN_vkCreateInstance>(next(VK_NULL_HANDLE, "vkCreateInstance"));
  const VkResult result = create(info, allocator, instance);
  if (result != VK_SUCCESS) return result;
  InstanceData data;
  data.next = next;
  data.destroy = reinterpret_cast<PFN_vkDestroyInstance>(next(*instance, "vkDestroyInstance"));
  std::lock_guard lock(gMutex);
  gInstances[key(*instance)] = data;
  return VK_SUCCESS;
}

VKAPI_ATTR void VKAPI_CALL DestroyInstance(VkInstance instance,
                                           const VkAllocationCallbacks* allocator) {
  if (!instance) return;
  const InstanceData data = instanceData(key(instance));
  data.destroy(instance, allocator);
  std::lock_guard lock(gMutex);
  gInstances.erase(key(instance));
}

VKAPI_ATTR VkResult VKAPI_CALL CreateDevice(VkPhysicalDevice physical,
                                            const VkDeviceCreateInfo* info,
                                            const VkAllocationCallbacks* allocator,
                                            VkDevice* device) {
  auto* chain = static_cast<VkLayerDeviceCreateInfo*>(const_cast<void*>(info->pNext));
  while (chain && !(chain->sType == VK_STRUCTURE_TYPE_LOADER_DEVICE_CREATE_INFO &&
                    chain->function == VK_LAYER_LINK_INFO)) {
    chain = static_cast<VkLayerDeviceCreateInfo*>(const_cast<void*>(chain->pNext));
  }
  if (!chain) return VK_ERROR_INITIALIZATION_FAILED;
  const PFN_vkGetInstanceProcAddr nextInstance = chain->u.pLayerInfo->pfnNextGetInstanceProcAddr;
  const PFN_vkGetDeviceProcAddr next = chain->u.pLayerInfo->pfnNextGetDeviceProcAddr;
  chain->u.pLayerInfo = chain->u.pLayerInfo->pNext;
  const auto create =
      reinterpret_cast<PFN_vkCreateDevice>(nextInstance(VK_NULL_HANDLE, "vkCreateDevice"));
  const VkResult result = create(physical, info, allocator, device);
  if (result != VK_SUCCESS) return result;
  auto* data = new DeviceData;
  data->next = next;
#define VKROT_NEXT(member, name) data->member = reinterpret_cast<PFN_##name>(next(*device, #name))
  VKROT_NEXT(destroy, vkDestroyDevice);
  VKROT_NEXT(allocateMemory, vkAllocateMemory);
  VKROT_NEXT(mapMemory, vkMapMemory);
  VKROT_NEXT(createComputePipelines, vkCreateComputePipelines);
  VKROT_NEXT(queueSubmit, vkQueueSubmit);
  VKROT_NEXT(waitForFences, vkWaitForFences);
  VKROT_NEXT(createBuffer, vkCreateBuffer);
  VKROT_NEXT(destroyBuffer, vkDestroyBuffer);
  VKROT_NEXT(queueWaitIdle, vkQueueWaitIdle);
  VKROT_NEXT(deviceWaitIdle, vkDeviceWaitIdle);
  VKROT_NEXT(getFenceStatus, vkGetFenceStatus);
#undef VKROT_NEXT
  std::lock_guard lock(gMutex);
  gDevices[key(*device)] = data;
  return VK_SUCCESS;
}

// ---- device

VKAPI_ATTR void VKAPI_CALL DestroyDevice(VkDevice device, const VkAllocationCallbacks* allocator) {
  if (!device) return;
  DeviceData* data = nullptr;
  {
    std::lock_guard lock(gMutex);
    data = gDevices.at(key(device));
    gDevices.erase(key(device));
  }
  data->destroy(device, allocator);
  delete data;
}

VKAPI_ATTR VkResult VKAPI_CALL AllocateMemory(VkDevice device, const VkMemoryAllocateInfo* info,
                                              const VkAllocationCallbacks* allocator,
                                              VkDeviceMemory* memory) {
  DeviceData& d = deviceData(key(device));
  if (const VkResult r = fault(kAllocateMemory); r != VK_SUCCESS) {
    *memory = VK_NULL_HANDLE;
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  return d.allocateMemory(device, info, allocator, memory);
}

VKAPI_ATTR VkResult VKAPI_CALL MapMemory(VkDevice device, VkDeviceMemory memory,
                                         VkDeviceSize offset, VkDeviceSize size,
                                         VkMemoryMapFlags flags, void** data) {
  DeviceData& d = deviceData(key(device));
  if (const VkResult r = fault(kMapMemory); r != VK_SUCCESS) {
    *data = nullptr;
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  return d.mapMemory(device, memory, offset, size, flags, data);
}

VKAPI_ATTR VkResult VKAPI_CALL CreateComputePipelines(VkDevice device, VkPipelineCache cache,
                                                      uint32_t count,
                                                      const VkComputePipelineCreateInfo* infos,
                                                      const VkAllocationCallbacks* allocator,
                                                      VkPipeline* pipelines) {
  DeviceData& d = deviceData(key(device));
  if (const VkResult r = fault(kCreateComputePipelines); r != VK_SUCCESS) {
    for (uint32_t i = 0; i < count; ++i) pipelines[i] = VK_NULL_HANDLE;
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  return d.createComputePipelines(device, cache, count, infos, allocator, pipelines);
}

VKAPI_ATTR VkResult VKAPI_CALL CreateBuffer(VkDevice device, const VkBufferCreateInfo* info,
                                            const VkAllocationCallbacks* allocator,
                                            VkBuffer* buffer) {
  DeviceData& d = deviceData(key(device));
  if (gProbe.exchange(false)) {
    // An invalid call of this layer's own: VK_LAYER_KHRONOS_validation reports it only if it
    // sits between this layer and the driver (VUID-VkBufferCreateInfo-size-00912).
    VkBufferCreateInfo invalid = *info;
    invalid.size = 0;
    VkBuffer probe = VK_NULL_HANDLE;
    if (d.createBuffer(device, &invalid, allocator, &probe) == VK_SUCCESS && probe) {
      d.destroyBuffer(device, probe, allocator);
    }
  }
  if (const VkResult r = fault(kCreateBuffer); r != VK_SUCCESS) {
    *buffer = VK_NULL_HANDLE;
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  return d.createBuffer(device, info, allocator, buffer);
}

// Queues share their device's dispatch key.
VKAPI_ATTR VkResult VKAPI_CALL QueueSubmit(VkQueue queue, uint32_t count,
                                           const VkSubmitInfo* submits, VkFence fence) {
  DeviceData& d = deviceData(key(queue));
  if (const VkResult r = fault(kQueueSubmit); r != VK_SUCCESS) {
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  if (d.lost) return VK_ERROR_DEVICE_LOST;
  return d.queueSubmit(queue, count, submits, fence);
}

VKAPI_ATTR VkResult VKAPI_CALL WaitForFences(VkDevice device, uint32_t count, const VkFence* fences,
                                             VkBool32 waitAll, uint64_t timeout) {
  DeviceData& d = deviceData(key(device));
  const VkResult real = d.waitForFences(device, count, fences, waitAll, timeout);
  if (const VkResult r = fault(kWaitForFences); r != VK_SUCCESS) {
    if (r == VK_ERROR_DEVICE_LOST) d.lost = true;
    return r;
  }
  return d.lost ? VK_ERROR_DEVICE_LOST : real;
}

VKAPI_ATTR VkResult VKAPI_CALL QueueWaitIdle(VkQueue queue) {
  DeviceData& d = deviceData(key(queue));
  const VkResult real = d.queueWaitIdle(queue);
  return d.lost ? VK_ERROR_DEVICE_LOST : real;
}

VKAPI_ATTR VkResult VKAPI_CALL DeviceWaitIdle(VkDevice device) {
  DeviceData& d = deviceData(key(device));
  const VkResult real = d.deviceWaitIdle(device);
  return d.lost ? VK_ERROR_DEVICE_LOST : real;
}

VKAPI_ATTR VkResult VKAPI_CALL GetFenceStatus(VkDevice device, VkFence fence) {
  DeviceData& d = deviceData(key(device));
  const VkResult real = d.getFenceStatus(device, fence);
  return d.lost ? VK_ERROR_DEVICE_LOST : real;
}

PFN_vkVoidFunction deviceFunction(const char* name) {
#define VKROT_HOOK(name) \
  if (std::strcmp(n, "vk" #name) == 0) return reinterpret_cast<PFN_vkVoidFunction>(name)
  const char* n = name;
  VKROT_HOOK(DestroyDevice);
  VKROT_HOOK(AllocateMemory);
  VKROT_HOOK(MapMemory);
  VKROT_HOOK(CreateComputePipelines);
  VKROT_HOOK(CreateBuffer);
  VKROT_HOOK(QueueSubmit);
  VKROT_HOOK(WaitForFences);
  VKROT_HOOK(QueueWaitIdle);
  VKROT_HOOK(DeviceWaitIdle);
  VKROT_HOOK(GetFenceStatus);
#undef VKROT_HOOK
  return nullptr;
}

}  // namespace

VKROT_EXPORT VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL vkGetDeviceProcAddr(VkDevice device,
                                                                          const char* name);

VKROT_EXPORT VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL vkGetInstanceProcAddr(VkInstance instance,
                                                                            const char* name) {
  if (std::strcmp(name, "vkGetInstanceProcAddr") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(vkGetInstanceProcAddr);
  }
  if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(vkGetDeviceProcAddr);
  }
  if (std::strcmp(name, "vkCreateInstance") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(CreateInstance);
  }
  if (std::strcmp(name, "vkDestroyInstance") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(DestroyInstance);
  }
  if (std::strcmp(name, "vkCreateDevice") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(CreateDevice);
  }
  if (PFN_vkVoidFunction f = deviceFunction(name)) return f;
  if (!instance) return nullptr;
  return instanceData(key(instance)).next(instance, name);
}

VKROT_EXPORT VKAPI_ATTR PFN_vkVoidFunction VKAPI_CALL vkGetDeviceProcAddr(VkDevice device,
                                                                          const char* name) {
  if (std::strcmp(name, "vkGetDeviceProcAddr") == 0) {
    return reinterpret_cast<PFN_vkVoidFunction>(vkGetDeviceProcAddr);
  }
  if (PFN_vkVoidFunction f = deviceFunction(name)) return f;
  return deviceData(key(device)).next(device, name);
}

VKROT_EXPORT VKAPI_ATTR VkResult VKAPI_CALL
vkNegotiateLoaderLayerInterfaceVersion(VkNegotiateLayerInterface* version) {
  if (version->sType != LAYER_NEGOTIATE_INTERFACE_STRUCT) return VK_ERROR_INITIALIZATION_FAILED;
  if (version->loaderLayerInterfaceVersion > 2) version->loaderLayerInterfaceVersion = 2;
  version->pfnGetInstanceProcAddr = vkGetInstanceProcAddr;
  version->pfnGetDeviceProcAddr = vkGetDeviceProcAddr;
  version->pfnGetPhysicalDeviceProcAddr = nullptr;
  return VK_SUCCESS;
}

// ---- control, for a test in the process that holds the layer

// Fails call number `nth` (counted from now) of `kind` (an index into the list at the top;
// -1: none) with `result`; resets every count.
VKROT_EXPORT void vkrotFaultConfigure(int kind, long nth, int result) {
  for (auto& c : gCounts) c = 0;
  gInjected = 0;
  gFailResult = result;
  gFailNth = nth;
  gFailKind = kind;
}

// Calls of `kind` since the last vkrotFaultConfigure.
VKROT_EXPORT long vkrotFaultCount(int kind) {
  return gCounts[kind].load();
}

// Failures injected since the last vkrotFaultConfigure.
VKROT_EXPORT long vkrotFaultInjected() {
  return gInjected.load();
}

// With `on`, the next vkCreateBuffer first makes an invalid vkCreateBuffer of its own (probe).
VKROT_EXPORT void vkrotFaultProbe(int on) {
  gProbe = on != 0;
}
