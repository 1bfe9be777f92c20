// What the Vulkan fault tests share: the layers they enable, the call kinds and results they
// inject (vk_fault_test.cpp: the Engine in this process; vk_fault_cli_test.cpp: the vkrot
// tool), a warm pipeline cache directory, and the tally they report.
#pragma once

#include <stdlib.h>
#include <vulkan/vulkan.h>

#include <filesystem>
#include <stdexcept>
#include <string>

namespace vkrot::test {

// Both layers for every instance of this process and of the vkrot tool it runs: the fault layer
// closest to the application, then validation (ValidationSitsBelowTheFaultLayer checks where
// the loader really put them). Set before main, before anything can load Vulkan.
inline const bool kLayersEnabled = [] {
  ::setenv("VK_ADD_LAYER_PATH", VKROT_VK_FAULT_LAYER_DIR, 1);
  ::setenv("VK_INSTANCE_LAYERS", "VK_LAYER_VKROT_fault:VK_LAYER_KHRONOS_validation", 1);
  return true;
}();

// The layer's call kinds, in its order.
enum Kind {
  kAllocateMemory,
  kMapMemory,
  kCreateComputePipelines,
  kQueueSubmit,
  kWaitForFences,
  kCreateBuffer
};
inline const char* const kKindNames[] = {"vkAllocateMemory",         "vkMapMemory",
                                         "vkCreateComputePipelines", "vkQueueSubmit",
                                         "vkWaitForFences",          "vkCreateBuffer"};

struct FaultCase {
  Kind kind;
  VkResult result;
  const char* resultName;
};
inline const FaultCase kCases[] = {
    {kAllocateMemory, VK_ERROR_OUT_OF_DEVICE_MEMORY, "VK_ERROR_OUT_OF_DEVICE_MEMORY"},
    {kAllocateMemory, VK_ERROR_OUT_OF_HOST_MEMORY, "VK_ERROR_OUT_OF_HOST_MEMORY"},
    {kMapMemory, VK_ERROR_MEMORY_MAP_FAILED, "VK_ERROR_MEMORY_MAP_FAILED"},
    {kCreateComputePipelines, VK_ERROR_OUT_OF_HOST_MEMORY, "VK_ERROR_OUT_OF_HOST_MEMORY"},
    {kQueueSubmit, VK_ERROR_DEVICE_LOST, "VK_ERROR_DEVICE_LOST"},
    {kQueueSubmit, VK_ERROR_OUT_OF_HOST_MEMORY, "VK_ERROR_OUT_OF_HOST_MEMORY"},
    {kWaitForFences, VK_ERROR_DEVICE_LOST, "VK_ERROR_DEVICE_LOST"},
    {kCreateBuffer, VK_ERROR_OUT_OF_DEVICE_MEMORY, "VK_ERROR_OUT_OF_DEVICE_MEMORY"},
};

// (removed when the process exits).
inline std::filesystem::path cacheDir() {
  struct Dir {
    Dir() {
      std::string pattern =
          (std::filesystem::temp_directory_path() / "vkrot-vkfault-cache-XXXXXX").string();
      if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
      path = pattern;
    }
    ~Dir() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
    std::filesystem::path path;
  };
  static const Dir dir;
  return dir.path;
}

struct Tally {
  int injected = 0, thrown = 0, recovered = 0, clean = 0;
};

}  // namespace vkrot::test
