#include "gpu/pipeline_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>
#include <vector>

namespace vkrot::gpu {
namespace {

std::string hex(const std::uint8_t* bytes, std::size_t n) {
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[bytes[i] >> 4];
    s += digits[bytes[i] & 15];
  }
  return s;
}

std::string hex32(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%0*x", digits, v);
  return buf;
}

// One file per device and driver build: a driver update changes driverVersion or the UUID and
// so starts a new file rather than offering the driver a cache it would reject.
std::string fileName(const vk::PhysicalDeviceProperties& p) {
  return "pipelines-" + hex32(p.vendorID, 4) + "-" + hex32(p.deviceID, 4) + "-" +
         hex32(p.driverVersion, 8) + "-" + hex(p.pipelineCacheUUID.data(), VK_UUID_SIZE) + ".bin";
}

std::vector<std::byte> readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> bytes(chars.size());
  if (!chars.empty()) std::memcpy(bytes.data(), chars.data(), chars.size());
  return bytes;
}

}  // namespace

std::string defaultPipelineCacheDir() {
  if (const char* dir = std::getenv("VKROT_CACHE_DIR"); dir && *dir) return dir;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/vkrot";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/vkrot";
  return {};
}

bool pipelineCacheHeaderMatches(std::span<const std::byte> blob,
                                const vk::PhysicalDeviceProperties& device) {
  // VkPipelineCacheHeaderVersionOne: headerSize, headerVersion, vendorID, deviceID (uint32 each,
  // little endian on every platform vkrot builds for), pipelineCacheUUID[16].
  constexpr std::size_t kHeaderBytes = 16 + VK_UUID_SIZE;
  if (blob.size() < kHeaderBytes) return false;
  std::uint32_t words[4];
  std::memcpy(words, blob.data(), sizeof words);
  return words[0] >= kHeaderBytes && words[0] <= blob.size() &&
         words[1] == static_cast<std::uint32_t>(vk::PipelineCacheHeaderVersion::eOne) &&
         words[2] == device.vendorID && words[3] == device.deviceID &&
         std::memcmp(blob.data() + 16, device.pipelineCacheUUID.data(), VK_UUID_SIZE) == 0;
}

PipelineCache::PipelineCache(const Context& context, const std::string& dir) {
  const std::string directory = dir.empty() ? defaultPipelineCacheDir() : dir;
  if (directory != "-" && !directory.empty()) path_ = directory + "/" + fileName(context.properties());
  std::vector<std::byte> blob;
  if (!path_.empty()) blob = readFile(path_);
  loaded_ = pipelineCacheHeaderMatches(blob, context.properties());
  if (!loaded_) blob.clear();
  cache_ = vk::raii::PipelineCache(context.device(),
                                   vk::PipelineCacheCreateInfo({}, blob.size(), blob.data()));
}

PipelineCache::~PipelineCache() {
  try {
    save();
  } catch (...) {
    // Destructors do not throw; a cache that cannot be written is simply not written.
  }
}

bool PipelineCache::save() {
  if (!changed_ || path_.empty()) return false;
  changed_ = false;
  const auto data = cache_.getData();
  std::error_code error;
  const std::filesystem::path target(path_);
  std::filesystem::create_directories(target.parent_path(), error);
  const std::string temporary = path_ + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    if (!out.flush()) {
      std::filesystem::remove(temporary, error);
      return false;
    }
  }
  std::filesystem::rename(temporary, target, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    return false;
  }
  return true;
}

}  // namespace vkrot::gpu
