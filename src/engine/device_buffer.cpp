#include "vkrot/device_buffer.hpp"

#include <cstring>
#include <string>
#include <vector>

#include "engine/engine_access.hpp"
#include "gpu/buffer.hpp"
#include "gpu/shared_device.hpp"
#include "gpu/vk_error.hpp"

namespace vkrot {
namespace {

std::size_t elementBytes(DeviceBuffer::Kind kind) {
  switch (kind) {
    case DeviceBuffer::Kind::PointsXyz: return 12;
    case DeviceBuffer::Kind::PointsXyzw:
    case DeviceBuffer::Kind::Quaternions: return 16;
    case DeviceBuffer::Kind::Floats: return 4;
  }
  return 16;
}

const char* kindName(DeviceBuffer::Kind kind) {
  switch (kind) {
    case DeviceBuffer::Kind::PointsXyz: return "xyz points";
    case DeviceBuffer::Kind::PointsXyzw: return "xyzw points";
    case DeviceBuffer::Kind::Quaternions: return "quaternions";
    case DeviceBuffer::Kind::Floats: return "floats";
  }
  return "?";
}

}  // namespace

struct DeviceBuffer::Impl {
  Kind kind;
  std::size_t count;
  std::shared_ptr<gpu::SharedDevice> device;  // null for the CPU backends
  std::unique_ptr<gpu::Buffer> buffer;
  std::vector<glm::vec4> host;  // the CPU backends' memory (16-byte aligned)

  ~Impl() {
    if (buffer) device->unregisterBuffer(buffer.get());
  }
  std::byte* data() const {
    return buffer ? buffer->mapped() : reinterpret_cast<std::byte*>(const_cast<glm::vec4*>(host.data()));
  }
  void check(const char* what, std::size_t n, std::size_t bytes, bool kindOk) const {
    if (!kindOk || bytes != elementBytes(kind)) {
      throw Error(Error::Kind::InvalidArgument, std::string("DeviceBuffer::") + what +
                                                    ": the element type does not match the buffer's " +
                                                    kindName(kind));
    }
    if (n != count) {
      throw Error(Error::Kind::InvalidArgument, std::string("DeviceBuffer::") + what + ": " +
                                                    std::to_string(n) + " elements for a buffer of " +
                                                    std::to_string(count));
    }
  }
  void upload(const void* src, std::size_t n, std::size_t bytes, bool kindOk) {
    check("upload", n, bytes, kindOk);
    std::memcpy(data(), src, n * bytes);
    if (buffer) buffer->flush(n * bytes);
  }
  void download(void* dst, std::size_t n, std::size_t bytes, bool kindOk) const {
    check("download", n, bytes, kindOk);
    if (buffer) buffer->invalidate(n * bytes);
    std::memcpy(dst, data(), n * bytes);
  }
};

DeviceBuffer::DeviceBuffer(Engine& engine, Kind kind, std::size_t count) : impl_(std::make_unique<Impl>()) {
  if (count == 0) throw Error(Error::Kind::InvalidArgument, "DeviceBuffer: count must be at least 1");
  impl_->kind = kind;
  impl_->count = count;
  const std::size_t bytes = count * elementBytes(kind);
  if (gpu::Runtime* runtime = EngineAccess::runtime(engine)) {
    impl_->device = runtime->sharedDevicePtr();
    impl_->buffer = gpu::translateVulkanErrors("allocating a DeviceBuffer", [&] {
      return std::make_unique<gpu::Buffer>(impl_->device->context(), bytes, gpu::MemoryKind::HostVisible);
    });
    impl_->device->registerBuffer(impl_->buffer.get());
  } else {
    impl_->host.resize((bytes + 15) / 16);
  }
}

DeviceBuffer::~DeviceBuffer() = default;
DeviceBuffer::DeviceBuffer(DeviceBuffer&&) noexcept = default;
DeviceBuffer& DeviceBuffer::operator=(DeviceBuffer&&) noexcept = default;

DeviceBuffer::Kind DeviceBuffer::kind() const { return impl_->kind; }
std::size_t DeviceBuffer::size() const { return impl_->count; }

void DeviceBuffer::upload(std::span<const glm::vec3> d) { impl_->upload(d.data(), d.size(), 12, impl_->kind == Kind::PointsXyz); }
void DeviceBuffer::upload(std::span<const glm::vec4> d) {
  impl_->upload(d.data(), d.size(), 16, impl_->kind == Kind::PointsXyzw || impl_->kind == Kind::Quaternions);
}
void DeviceBuffer::upload(std::span<const glm::quat> d) { impl_->upload(d.data(), d.size(), 16, impl_->kind == Kind::Quaternions); }
void DeviceBuffer::upload(std::span<const float> d) { impl_->upload(d.data(), d.size(), 4, impl_->kind == Kind::Floats); }
void DeviceBuffer::download(std::span<glm::vec3> d) const { impl_->download(d.data(), d.size(), 12, impl_->kind == Kind::PointsXyz); }
void DeviceBuffer::download(std::span<glm::vec4> d) const {
  impl_->download(d.data(), d.size(), 16, impl_->kind == Kind::PointsXyzw || impl_->kind == Kind::Quaternions);
}
void DeviceBuffer::download(std::span<glm::quat> d) const { impl_->download(d.data(), d.size(), 16, impl_->kind == Kind::Quaternions); }
void DeviceBuffer::download(std::span<float> d) const { impl_->download(d.data(), d.size(), 4, impl_->kind == Kind::Floats); }

PointSpan DeviceBuffer::points() {
  if (impl_->kind == Kind::PointsXyz) return std::span<glm::vec3>(reinterpret_cast<glm::vec3*>(impl_->data()), impl_->count);
  if (impl_->kind == Kind::PointsXyzw) return std::span<glm::vec4>(reinterpret_cast<glm::vec4*>(impl_->data()), impl_->count);
  throw Error(Error::Kind::InvalidArgument, std::string("DeviceBuffer::points: the buffer holds ") + kindName(impl_->kind));
}

std::span<glm::quat> DeviceBuffer::quats() {
  if (impl_->kind != Kind::Quaternions) {
    throw Error(Error::Kind::InvalidArgument, std::string("DeviceBuffer::quats: the buffer holds ") + kindName(impl_->kind));
  }
  return {reinterpret_cast<glm::quat*>(impl_->data()), impl_->count};
}

std::span<float> DeviceBuffer::floats() {
  if (impl_->kind != Kind::Floats) {
    throw Error(Error::Kind::InvalidArgument, std::string("DeviceBuffer::floats: the buffer holds ") + kindName(impl_->kind));
  }
  return {reinterpret_cast<float*>(impl_->data()), impl_->count};
}

}  // namespace vkrot
