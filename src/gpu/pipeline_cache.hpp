// The Vulkan pipeline cache, seeded from and written back to one file per device, so that a
// second process starts warm.
#pragma once

#include <cstddef>
#include <mutex>
#include <span>
#include <string>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"

namespace vkrot::gpu {

// Whether `blob` starts with a VkPipelineCacheHeaderVersionOne written for this device (vendor,
// device and pipelineCacheUUID); drivers reject anything else, so vkrot does not even offer it.
bool pipelineCacheHeaderMatches(std::span<const std::byte> blob,
                                const vk::PhysicalDeviceProperties& device);

class PipelineCache {
 public:
  // `dir`: the directory (created when saving); empty or "-": no file. Which directory is the
  // engine's policy (vkrot::engine::pipelineCacheDir); this layer reads no environment.
  // A missing, unreadable, truncated or foreign file is ignored: the cache starts empty.
  PipelineCache(const Context& context, const std::string& dir);
  // Saves if pipelines were created since the last save.
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  const vk::raii::PipelineCache& cache() const { return cache_; }
  // A pipeline was created with cache(): save() will write. Thread-safe.
  void markChanged();
  // Writes the cache to its file if it changed: to a temporary file with a unique name
  // (mkstemp) in the same directory, flushed to disk (fsync), then renamed over the old one, so
  // that a reader never sees half a file, whatever other threads or processes write at the same
  // time (the last rename wins; every file is whole). Failures are ignored (a cache is an
  // optimisation); returns whether the file was written. Thread-safe.
  bool save();

  // The file, e.g. ~/.cache/vkrot/pipelines-10005-0000-00000001-<uuid>.bin; empty: disabled.
  const std::string& path() const { return path_; }
  // Whether a valid file for this device seeded the cache.
  bool loaded() const { return loaded_; }

 private:
  std::string path_;
  bool loaded_ = false;
  std::mutex mutex_;  // guards changed_ and the file writing
  bool changed_ = false;
  vk::raii::PipelineCache cache_{nullptr};
};

}  // namespace vkrot::gpu
