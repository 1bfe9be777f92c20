// vkrot's public API: an Engine that owns a compute device (or the CPU reference) and rotates
// buffers of points and quaternions.
//
// Conventions (DESIGN.md): glm::quat is stored x, y, z, w; build quaternions with
// vkrot::ref::quatFromWxyz / quatFromXyzw. Angles in radians, right-handed, counter-clockwise
// positive. Points are packed xyz (glm::vec3, 12-byte stride) or xyzw (glm::vec4, 16 bytes; w is
// copied through unchanged).
//
// Every call validates its arguments before any device work and throws vkrot::Error with
// Kind::InvalidArgument when they are wrong: mismatched lengths, partially overlapping input and
// output, a zero or non-finite uniform quaternion, a zero axis with a non-zero angle, non-finite
// uniform parameters. Per-element values are not checked: a NaN/Inf or degenerate element gives a
// non-finite result in that element only.
//
// Accuracy (float32, against double on the same inputs, q normalised in double):
// rotate and Rodrigues <= 8 FLT_EPSILON |p| per point; slerp angle error <= 4e-7 rad with
// | |q| - 1 | <= 4 FLT_EPSILON. The README lists the measured maxima per kernel and device.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/device.hpp"
#include "vkrot/error.hpp"
#include "vkrot/reference.hpp"

namespace vkrot {

using ref::SlerpPath;

enum class Backend {
  Vulkan,  // compute shaders on a Vulkan device
  Cpu,     // the scalar CPU reference (vkrot::ref); needs no Vulkan driver
};
const char* toString(Backend backend);

// Every Vulkan device, with `chosen` set on the one Engine(options) would use for
// options.device == selector (empty: the VKROT_DEVICE environment variable, else automatic:
// discrete GPU, then integrated, then any other). Throws Error(Kind::NoDevice) when there is no
// Vulkan driver at all; a selector that matches nothing leaves every `chosen` false.
std::vector<DeviceInfo> listDevices(const std::string& selector = {});

// Whether the Khronos validation layer (VK_LAYER_KHRONOS_validation) is installed.
bool validationLayerAvailable();

struct EngineOptions {
  Backend backend = Backend::Vulkan;
  // Device selector: an index into listDevices() ("1") or a case-insensitive substring of the
  // name ("llvmpipe"). Empty: the VKROT_DEVICE environment variable, else automatic.
  std::string device;
  // Enable VK_LAYER_KHRONOS_validation (Error(Kind::NoDevice) if it is not installed). Messages
  // of warning and error severity go to onValidationMessage (default: printed to stderr).
  bool validation = false;
  std::function<void(const ValidationMessage&)> onValidationMessage;
  // Directory of the on-disk Vulkan pipeline cache (one file per device and driver version,
  // read when the Engine starts, written after it creates pipelines), so that later processes
  // start warm. Empty: $VKROT_CACHE_DIR, else $XDG_CACHE_HOME/vkrot, else ~/.cache/vkrot.
  // "-": no file.
  std::string pipelineCacheDir;
  // Testing knobs: lower the device's limits to force calls to be split (0: the device's own).
  std::uint64_t maxStorageBufferRange = 0;  // bytes per binding per dispatch
  std::uint32_t maxWorkGroupCount = 0;      // workgroups per dispatch
  // Invocations per workgroup (0: each kernel's own: 64, or 256 for the CPU-device kernels).
  std::uint32_t workgroupSize = 0;
  // Testing knobs for the device paths (results are the same, bit for bit, on one device):
  bool forcePlainKernels = false;  // the portable kernels even where a device-tuned one exists
  bool forceStaging = false;       // the discrete-GPU path (device-local copies) on any device
  bool hostImport = true;          // let kernels use the caller's memory in place where possible
};

// A read-write view of points: glm::vec3 (packed xyz) or glm::vec4 (xyzw) elements.
class PointSpan {
 public:
  PointSpan(std::span<glm::vec3> s) : data_(&s.data()->x), size_(s.size()), stride_(3) {}
  PointSpan(std::span<glm::vec4> s) : data_(&s.data()->x), size_(s.size()), stride_(4) {}
  template <class R>
    requires std::convertible_to<R&, std::span<glm::vec3>>
  PointSpan(R& r) : PointSpan(std::span<glm::vec3>(r)) {}
  template <class R>
    requires std::convertible_to<R&, std::span<glm::vec4>>
  PointSpan(R& r) : PointSpan(std::span<glm::vec4>(r)) {}

  float* data() const { return data_; }
  std::size_t size() const { return size_; }        // points
  std::uint32_t stride() const { return stride_; }  // floats per point: 3 or 4

 private:
  float* data_;
  std::size_t size_;
  std::uint32_t stride_;
};

// A read-only view of points, as PointSpan.
class ConstPointSpan {
 public:
  ConstPointSpan(std::span<const glm::vec3> s) : data_(&s.data()->x), size_(s.size()), stride_(3) {}
  ConstPointSpan(std::span<const glm::vec4> s) : data_(&s.data()->x), size_(s.size()), stride_(4) {}
  ConstPointSpan(PointSpan s) : data_(s.data()), size_(s.size()), stride_(s.stride()) {}
  template <class R>
    requires std::convertible_to<const R&, std::span<const glm::vec3>>
  ConstPointSpan(const R& r) : ConstPointSpan(std::span<const glm::vec3>(r)) {}
  template <class R>
    requires std::convertible_to<const R&, std::span<const glm::vec4>>
  ConstPointSpan(const R& r) : ConstPointSpan(std::span<const glm::vec4>(r)) {}

  const float* data() const { return data_; }
  std::size_t size() const { return size_; }
  std::uint32_t stride() const { return stride_; }

 private:
  const float* data_;
  std::size_t size_;
  std::uint32_t stride_;
};

// Owns a compute device (Backend::Vulkan) or stands for the CPU reference (Backend::Cpu) and
// runs vkrot's kernels. Each call is synchronous: it validates, gets the data to the device,
// records all its chunks into one command buffer, submits once, waits, and gets the results
// back. On CPU devices and integrated GPUs the kernels work on the caller's arrays in place
// where the device can import them (large arrays, 16-byte aligned), else through mapped buffers;
// on discrete GPUs the data is staged through device-local memory. Calls larger than the
// device's maxStorageBufferRange or maxComputeWorkGroupCount are split into chunks
// automatically. An Engine is not thread-safe; use one per thread.
class Engine {
 public:
  // Creates the instance and device (Vulkan) — Error(Kind::NoDevice) says why none could be
  // used — or nothing (Cpu).
  explicit Engine(const EngineOptions& options = {});
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  Backend backend() const;
  // The device in use; nullptr for Backend::Cpu.
  const DeviceInfo* device() const;
  // One line for humans: "Vulkan: <device name> (<type>, <driver>)" or "CPU reference".
  std::string describe() const;

  // --- rotate by one quaternion: p' = q p q^-1 with q normalised in double on the host.
  void rotate(const glm::quat& q, PointSpan points);
  void rotate(const glm::quat& q, ConstPointSpan in, PointSpan out);

  // --- rotate point i by q[i] (each normalised on the device; a zero q[i] gives NaN).
  void rotate(std::span<const glm::quat> q, PointSpan points);
  void rotate(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);

  // --- Rodrigues rotation by `angle` radians about `axis` (any non-zero length); the sine and
  // cosine are computed once, in double, on the host.
  void rotateAxisAngle(const glm::dvec3& axis, double angle, PointSpan points);
  void rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out);

  // --- Rodrigues rotation of point i by axisAngle[i] = (axis x, y, z, angle in radians).
  // A zero axis leaves the point unchanged when the angle is 0 and gives NaN otherwise.
  void rotateAxisAngle(std::span<const glm::vec4> axisAngle, PointSpan points);
  void rotateAxisAngle(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);

  // --- out[i] = slerp(q0[i], q1[i], t[i]). out may be q0 or q1 itself (not a partial overlap).
  void slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
             std::span<const float> t, std::span<glm::quat> out,
             SlerpPath path = SlerpPath::Shortest);
  // --- out[i] = slerp(q0, q1, t[i]); the arc is set up once, in double, on the host.
  void slerp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
             std::span<glm::quat> out, SlerpPath path = SlerpPath::Shortest);

  // --- out[i] = a[i]·b[i] (b[i] first, then a[i]); not renormalised. out may be a or b.
  void compose(std::span<const glm::quat> a, std::span<const glm::quat> b,
               std::span<glm::quat> out);
  // --- out[i] = a[i]·b for one b (zero or non-finite b is rejected). out may be a.
  void compose(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);

  struct Impl;

 private:
  friend struct EngineAccess;  // tests and bench/vk_probe (src/engine/engine_access.hpp)
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot
