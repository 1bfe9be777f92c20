#include "gpu/pipeline_cache.hpp"

#include <unistd.h>

#include <cerrno>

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
  if (dir != "-" && !dir.empty()) path_ = dir + "/" + fileName(context.properties());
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

void PipelineCache::markChanged() {
  std::lock_guard lock(mutex_);
  changed_ = true;
}

namespace {

bool writeAll(int fd, const std::uint8_t* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

bool PipelineCache::save() {
  std::lock_guard lock(mutex_);
  if (!changed_ || path_.empty()) return false;
  changed_ = false;
  const auto data = cache_.getData();
  std::error_code error;
  const std::filesystem::path target(path_);
  std::filesystem::create_directories(target.parent_path(), error);
  // A unique name per writer: threads of one process and other processes never share one.
  std::string temporary = path_ + ".tmp-XXXXXX";
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) return false;
  bool ok = writeAll(fd, data.data(), data.size());
  ok = ::fsync(fd) == 0 && ok;
  ok = ::close(fd) == 0 && ok;
  if (!ok || ::rename(temporary.c_str(), path_.c_str()) != 0) {
    ::unlink(temporary.c_str());
    return false;
  }
  return true;
}

}  // namespace vkrot::gpu
