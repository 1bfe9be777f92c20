// vkrot::DeviceBuffer: an array that lives in the Engine's device memory, so that a chain of
// operations (compose -> per-point rotate -> slerp, ...) makes no host round trip.
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/engine.hpp"
#include "vkrot/export.hpp"

VKROT_API_BEGIN
namespace vkrot {

// An array of `count` elements of one kind, allocated on `engine`'s device (host-visible device
// memory, mapped; for the CPU backends plain host memory). Pass its views (points(), quats(),
// floats()) to any Engine operation in place of a span: on Vulkan the kernels bind the buffer
// itself, with no copy in or out. Fill it with upload(), read it with download().
//
// Thread safety and lifetime: as for any array passed to the Engine (the caller orders calls
// that write it against calls that read it; async calls: until their Future is ready). It
// keeps the device alive; it may outlive the Engine. Moves only.
class DeviceBuffer {
 public:
  enum class Kind {
    PointsXyz,    // glm::vec3, 12 bytes
    PointsXyzw,   // glm::vec4, 16 bytes
    Quaternions,  // glm::quat (x, y, z, w), 16 bytes
    Floats,       // float, 4 bytes (t, tau)
  };

  // Error(InvalidArgument) for count 0; Error(Vulkan) when the device has no memory for it.
  DeviceBuffer(Engine& engine, Kind kind, std::size_t count);
  ~DeviceBuffer();
  DeviceBuffer(DeviceBuffer&&) noexcept;
  DeviceBuffer& operator=(DeviceBuffer&&) noexcept;

  Kind kind() const;
  std::size_t size() const;  // elements

  // Copies host data in (its size must equal size(); the element type must match kind()).
  // Error(InvalidArgument) otherwise.
  void upload(std::span<const glm::vec3> data);
  void upload(std::span<const glm::vec4> data);  // PointsXyzw or Quaternions as vec4
  void upload(std::span<const glm::quat> data);
  void upload(std::span<const float> data);
  // Copies the contents out, with the same checks.
  void download(std::span<glm::vec3> data) const;
  void download(std::span<glm::vec4> data) const;
  void download(std::span<glm::quat> data) const;
  void download(std::span<float> data) const;

  // Views for Engine operations. Error(InvalidArgument) when the kind does not match
  // (points(): PointsXyz or PointsXyzw; quats(): Quaternions; floats(): Floats).
  PointSpan points();
  std::span<glm::quat> quats();
  std::span<float> floats();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot

VKROT_API_END
