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
// | |q| - 1 | <= 4 FLT_EPSILON; transform and transformInterpolated as stated at each. The README
// lists the measured maxima per kernel and device.
#pragma once

#include <chrono>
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

#include "vkrot/alignment.hpp"
#include "vkrot/convert.hpp"
#include "vkrot/device.hpp"
#include "vkrot/error.hpp"
#include "vkrot/export.hpp"
#include "vkrot/future.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/reference.hpp"
#include "vkrot/spline.hpp"
#include "vkrot/trajectory.hpp"

VKROT_API_BEGIN
namespace vkrot {

struct ExternalDevice;  // vkrot/external.hpp

using ref::SlerpPath;

enum class Backend {
  Vulkan,   // compute shaders on a Vulkan device
  Cpu,      // the scalar CPU reference (vkrot::ref); needs no Vulkan driver
  CpuFast,  // SIMD, multi-threaded CPU kernels (AVX-512/AVX2/SSE4/... picked at run time); no
            // Vulkan driver needed; within the same error bounds as the reference
  Auto,     // Vulkan on a hardware GPU when there is one, else CpuFast (see resolveBackend)
};
// "vulkan", "cpu", "cpu-fast", "auto".
const char* toString(Backend backend);

// Every Vulkan device, with `chosen` set on the one Engine(options) would use for
// options.device == selector (empty: the VKROT_DEVICE environment variable, else automatic:
// discrete GPU, then integrated, then any other). Throws Error(Kind::NoDevice) when there is no
// Vulkan driver at all; a selector that matches nothing leaves every `chosen` false.
std::vector<DeviceInfo> listDevices(const std::string& selector = {});

// Whether the Khronos validation layer (VK_LAYER_KHRONOS_validation) is installed.
bool validationLayerAvailable();

struct EngineOptions {
  Backend backend = Backend::Auto;
  // Backend::CpuFast (also when Auto picks it): threads for large calls, the caller included;
  // 0 = std::thread::hardware_concurrency(). Calls under 64 K elements use the caller only.
  // Results are the same bits for any thread count.
  unsigned threads = 0;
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

  // --- Sharing, batching and memory (Backend::Vulkan).
  // Use the process-wide device shared by every Engine made with the same device selector,
  // validation setting and pipeline-cache directory (instance, device, queue, pipelines: made
  // once, ~85 ms saved per Engine). false: a device of this Engine's own.
  bool shareDevice = true;
  // How long a call about to be submitted (or a batch of small calls about to be packed)
  // waits for other calls to join it (0: no added latency; calls that arrive while the device
  // is busy are batched anyway).
  std::chrono::microseconds maxBatchDelay{0};
  // Most bytes of host-visible and device-local staging this Engine keeps (default 256 MiB).
  // Staging grows with the calls up to this, never past a device limit; a call that needs more
  // runs in pieces. Staging unused for stagingIdle is freed.
  std::uint64_t maxStagingBytes = std::uint64_t(256) << 20;
  std::chrono::milliseconds stagingIdle{2000};
};

// Counters of one Engine since it was made (Engine::stats()).
struct EngineStats {
  std::uint64_t calls = 0;       // operations run (sync and async, not counting rejected ones)
  std::uint64_t submits = 0;     // vkQueueSubmit calls (Vulkan; 0 for the CPU backends)
  double callsPerSubmit = 0;     // calls / submits (0 when nothing was submitted)
  std::uint64_t bytesIn = 0;     // bytes of input arrays
  std::uint64_t bytesOut = 0;    // bytes of output arrays
  std::uint64_t queueWaits = 0;  // calls that waited for another's submission or a free lane
  std::uint64_t stagingBytes = 0;      // staging held now
  std::uint64_t peakStagingBytes = 0;  // most staging held at once
};

namespace detail {
// &p->x, or nullptr for an empty span's null data() (p->x on a null p is undefined behaviour).
template <class V>
auto firstComponent(V* p) {
  return p ? &p->x : nullptr;
}
}  // namespace detail

// The backend an Engine built with `options` uses, and why, without creating it. For Vulkan,
// Cpu and CpuFast that is the backend asked for ("requested"). For Auto:
//   * a device selector (options.device, else VKROT_DEVICE) means that device: Vulkan, whatever
//     its type ("device 'llvmpipe' selected by VKROT_DEVICE"); the Engine then fails as
//     Backend::Vulkan would if it matches nothing;
//   * else Vulkan when the automatic choice of listDevices() is a usable hardware GPU (discrete,
//     integrated or virtual): "hardware GPU: <name> (<type>)";
//   * else CpuFast: "no hardware GPU; lavapipe is slower" (a CPU device such as lavapipe runs
//     the kernels several times slower than the fast path), "no usable Vulkan device",
//     "no Vulkan device", or "no Vulkan driver" when there is no loader or driver at all.
// Never throws for want of Vulkan; `backend` is never Auto.
struct BackendChoice {
  Backend backend;
  std::string reason;
};
BackendChoice resolveBackend(const EngineOptions& options = {});

// A read-write view of points: glm::vec3 (packed xyz) or glm::vec4 (xyzw) elements.
class PointSpan {
 public:
  PointSpan(std::span<glm::vec3> s)
      : data_(detail::firstComponent(s.data())), size_(s.size()), stride_(3) {}
  PointSpan(std::span<glm::vec4> s)
      : data_(detail::firstComponent(s.data())), size_(s.size()), stride_(4) {}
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
  ConstPointSpan(std::span<const glm::vec3> s)
      : data_(detail::firstComponent(s.data())), size_(s.size()), stride_(3) {}
  ConstPointSpan(std::span<const glm::vec4> s)
      : data_(detail::firstComponent(s.data())), size_(s.size()), stride_(4) {}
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

// Uses a compute device (Backend::Vulkan), the CPU fast path or the CPU reference and runs
// vkrot's kernels. A synchronous call validates, gets the data to the device, records all its
// chunks into one command buffer, submits, waits, and gets the results back. On CPU devices and
// integrated GPUs the kernels work on the caller's arrays in place where the device can import
// them (large arrays, 16-byte aligned), else through mapped buffers; on discrete GPUs the data
// is staged through device-local memory. Calls larger than the device's maxStorageBufferRange or
// maxComputeWorkGroupCount are split into chunks automatically.
//
// Threads: an Engine is thread-safe. Any number of threads may call any of its methods at the
// same time (construction, move and destruction excepted), with results bit-identical to the
// same calls made one after another. Each call takes its own command buffer, fence, descriptor
// sets and staging from pools; submissions to the shared queue are serialised, and calls that
// arrive while the device is busy go out together in one vkQueueSubmit. Small Vulkan calls
// (under 2048 elements; 128 on CPU devices) are batched further: the calls waiting while a batch runs are packed
// into one command buffer and one dispatch per kernel and layout; every small call takes that
// path, alone or not, so batching never changes a bit. On CpuFast concurrent
// large calls share the pool's workers without putting more threads to work than there are
// workers plus callers. Calls on overlapping output arrays from different threads at once are
// the caller's race, as with any function writing memory.
//
// Asynchronous calls: each operation has an *Async twin that validates its arguments on the
// calling thread, queues the call and returns a vkrot::Future at once (errors, including
// invalid arguments, arrive through the future). The arrays must outlive the future (see
// future.hpp); the destructor waits for every queued call.
class Engine {
 public:
  // Creates the instance and device (Vulkan) — Error(Kind::NoDevice) says why none could be
  // used — the thread pool (CpuFast), or nothing (Cpu). Auto resolves as resolveBackend says;
  // if it picked a hardware GPU by itself and that device then cannot be set up, it uses
  // CpuFast and describe() gives the error.
  explicit Engine(const EngineOptions& options = {});

  // --- Embedding (vkrot/external.hpp, vkrot/record.hpp): a Vulkan Engine on the caller's own
  // device. It creates no instance or device and destroys none of the caller's handles; its
  // pipelines, pipeline cache and pools are made on that device (and are vkrot's). Host-array
  // calls work as usual and submit to device.queueFamily/queueIndex (see
  // ExternalDevice::queueMutex); vkrot::Recorder records kernels into the caller's command
  // buffers over the caller's VkBuffers. Engines on one VkDevice and queue share their pipelines.
  // options.backend must be Auto or Vulkan; options.device and options.validation do not apply
  // (the caller's instance has the layers it was made with): Error(Kind::InvalidArgument) when
  // set. Errors of a device that cannot be used: see ExternalDevice.
  explicit Engine(const ExternalDevice& device, const EngineOptions& options = {});
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  // The backend in use: Vulkan, Cpu or CpuFast (Auto is resolved at construction).
  Backend backend() const;
  // The device in use; nullptr for the CPU backends.
  const DeviceInfo* device() const;
  // One line for humans: "Vulkan: <device name> (<type>, <driver>)", "CPU reference (scalar)"
  // or "CPU fast path (<instruction set>, <n> threads)"; with Backend::Auto followed by why,
  // e.g. "CPU fast path (AVX2, 2 threads): no hardware GPU; lavapipe is slower".
  std::string describe() const;
  // Counters since construction (thread-safe).
  EngineStats stats() const;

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

  // --- rigid transform by one pose: p' = R p + t. R is pose.rotation normalised in double, then
  // it and pose.translation are rounded to float (transform_rigid.comp: quat_rotate_unit, then
  // + t). Error per point, with eps = FLT_EPSILON, against R p + t evaluated exactly from the
  // double pose:
  //   |p' - (R p + t)| <= 8 eps |p| + eps |t|
  // Derivation: the float rotation, rounding of R included, is held to 7.5 eps |p| (the rotate
  // bound less the 0.5 eps |p| below; measured 3.3 eps |p| over 2^20 points on lavapipe);
  // rounding t costs (eps/2) |t| and the final addition (eps/2) |p'| <= (eps/2)(|p| + |t|).
  // Far from the origin, shift by an offset in double first (Pose::offsetFor). For a float q,
  // transform(Pose{q in double, 0}) gives the same values as rotate(q) (a zero translation
  // runs the rotate kernel). Error(InvalidArgument)
  // for a zero or non-finite rotation or a translation that is not finite in float; otherwise
  // as rotate.
  void transform(const Pose& pose, PointSpan points);
  void transform(const Pose& pose, ConstPointSpan in, PointSpan out);

  // --- per-point pose interpolation (LiDAR de-skew, deskew.comp): point i gets
  // p' = R(tau[i]) p + t(tau[i]) with R(tau) the shortest-path slerp start.rotation (tau = 0) ->
  // end.rotation (tau = 1), its arc set up once in double and each R(tau) evaluated as the
  // slerp_arc kernel does (quat_slerp_arc, the same float formula as Engine::slerp(q0, q1, t)),
  // applied by quat_rotate_unit; and t(tau) = t0 + tau (t1 - t0), with t1 - t0 taken in double.
  // tau outside [0, 1] extrapolates, as interpolate(start, end, tau) does. With rotateOnly only
  // R(tau) is applied (for normals). Error per point against interpolate(start, end, tau)
  // applied exactly, for tau in [-0.5, 1.5]:
  //   <= (8e-7 + 8.5 eps) |p| + 1.5 eps |t0| + 2 eps |tau| |t1 - t0|
  //   rotateOnly: <= (8e-7 + 8 eps) |p|
  // Derivation: the slerp's sphere-angle bound of 4e-7 rad is at most 8e-7 rad of 3-D rotation;
  // applying the float quaternion costs the rotate bound, 8 eps |p|; rounding t0, t1 - t0, the
  // product tau dt, the sum t0 + tau dt and the final addition cost eps/2 of each magnitude
  // (|t0|, |tau dt|, |tau dt|, |t0| + |tau dt|, |p| + |t0| + |tau dt|). Measured on lavapipe
  // over 2^20 points (0.3 rad, 2 m, tau in [-0.5, 1.5]): 0.72 of this bound; rotation part
  // 5.9e-7 |p|. tau has one value per point; a NaN or Inf tau or point gives a non-finite
  // result in that element only. Error(InvalidArgument) for mismatched lengths or layouts, tau
  // sharing memory with the output, and the pose checks of transform (both poses, whether or
  // not rotateOnly; also t1 - t0 must fit in float).
  void transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau,
                             PointSpan points, bool rotateOnly = false);
  void transformInterpolated(const Pose& start, const Pose& end, std::span<const float> tau,
                             ConstPointSpan in, PointSpan out, bool rotateOnly = false);

  // --- Asynchronous twins of the operations above: same arguments, same results; see the
  // class comment and future.hpp for the lifetime rule.
  Future rotateAsync(const glm::quat& q, PointSpan points);
  Future rotateAsync(const glm::quat& q, ConstPointSpan in, PointSpan out);
  Future rotateAsync(std::span<const glm::quat> q, PointSpan points);
  Future rotateAsync(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
  Future rotateAxisAngleAsync(const glm::dvec3& axis, double angle, PointSpan points);
  Future rotateAxisAngleAsync(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out);
  Future rotateAxisAngleAsync(std::span<const glm::vec4> axisAngle, PointSpan points);
  Future rotateAxisAngleAsync(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);
  Future slerpAsync(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                    std::span<const float> t, std::span<glm::quat> out,
                    SlerpPath path = SlerpPath::Shortest);
  Future slerpAsync(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                    std::span<glm::quat> out, SlerpPath path = SlerpPath::Shortest);
  Future composeAsync(std::span<const glm::quat> a, std::span<const glm::quat> b,
                      std::span<glm::quat> out);
  Future composeAsync(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);
  Future transformAsync(const Pose& pose, PointSpan points);
  Future transformAsync(const Pose& pose, ConstPointSpan in, PointSpan out);
  Future transformInterpolatedAsync(const Pose& start, const Pose& end, std::span<const float> tau,
                                    PointSpan points, bool rotateOnly = false);
  Future transformInterpolatedAsync(const Pose& start, const Pose& end, std::span<const float> tau,
                                    ConstPointSpan in, PointSpan out, bool rotateOnly = false);

  // --- Rotation maths: batched conversions and element-wise operations (vkrot/convert.hpp
  // states the layouts, conventions and bounds; implemented in src/engine/convert.cpp).

  // out = the rotations of `in` (layout `from`, floatsPerRotation(from.format) floats each)
  // written in layout `to`; out.size() must be N * floatsPerRotation(to.format). With `to` an
  // Euler layout, `gimbalLock` (empty, or N flags) receives 1 for each element at gimbal lock
  // (its third angle set to 0), else 0. in and out may be the same array when both formats have
  // as many floats; otherwise disjoint.
  void convert(const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
               std::span<float> out, std::span<std::uint32_t> gimbalLock = {});
  Future convertAsync(const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
                      std::span<float> out, std::span<std::uint32_t> gimbalLock = {});
  // out[i] = q[i] / |q[i]| (in place allowed).
  void normalize(std::span<const glm::quat> q, std::span<glm::quat> out);
  Future normalizeAsync(std::span<const glm::quat> q, std::span<glm::quat> out);
  // out[i] = conj(q[i]) = (-x, -y, -z, w), |q| kept (in place allowed).
  void conjugate(std::span<const glm::quat> q, std::span<glm::quat> out);
  Future conjugateAsync(std::span<const glm::quat> q, std::span<glm::quat> out);
  // out[i] = q[i]^-1 = conj(q[i]) / |q[i]|^2 (in place allowed).
  void inverse(std::span<const glm::quat> q, std::span<glm::quat> out);
  Future inverseAsync(std::span<const glm::quat> q, std::span<glm::quat> out);
  // out[i] = the angle in [0, pi] (radians) of the rotation a[i]^-1 b[i].
  void angleBetween(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<float> out);
  Future angleBetweenAsync(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<float> out);
  // out[i] = the shortest-arc unit quaternion turning direction u[i] onto v[i] (opposite
  // vectors: 180 degrees about an axis perpendicular to u[i]; a zero vector: NaN).
  void rotationBetween(std::span<const glm::vec3> u, std::span<const glm::vec3> v, std::span<glm::quat> out);
  Future rotationBetweenAsync(std::span<const glm::vec3> u, std::span<const glm::vec3> v,
                              std::span<glm::quat> out);

  // --- Rotation maths: interpolation along a trajectory (vkrot/trajectory.hpp;
  // src/engine/trajectory.cpp).

  // --- keyframe slerp with SciPy Slerp's semantics (keyframe_slerp.comp): out[i] is the rotation
  // at time timeOrigin + times[i] along K >= 2 keyframes (keyTimes strictly increasing and
  // finite; keyRotations non-zero and finite), the shortest-path slerp between the two keyframes
  // around it (at a keyframe time, that keyframe's rotation). Each query does a binary search on
  // the device (log2 K reads). A time outside [keyTimes[0], keyTimes[K-1]] (after rounding to
  // float relative to timeOrigin) is Error(InvalidArgument) naming the query's index and time,
  // or is clamped with OutOfRange::Clamp; a NaN query time is always an error. Error, against
  // the long-double slerp of the double keyframes at the float query time: angle <= 8e-7 rad on
  // the unit 3-sphere (half the 3-D rotation angle), | |q| - 1 | <= 4 FLT_EPSILON (measured: see
  // the README). out may not share memory with times. The keyframe table is built in double on
  // the calling thread (64 bytes per keyframe).
  void slerpKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                      std::span<const float> times, std::span<glm::quat> out,
                      const KeyframeOptions& options = {});
  // --- de-skew along a trajectory of K >= 2 keyframe poses (deskew_keyframes.comp): point i at
  // time timeOrigin + times[i] gets p' = R(t) p + T(t), with R(t) the keyframe slerp of the
  // poses' rotations (as slerpKeyframes) and T(t) the translation linear in time between the
  // same two keyframes (T_s + u (T_(s+1) - T_s), the difference taken in double). With rotateOnly
  // only R(t) is applied (normals). Times outside the key range: options.outside, as
  // slerpKeyframes (Error names the point's index). Error per point against the exact
  // interpolation of the double poses, for |u| <= 1:
  //   <= (1.6e-6 + 8.5 eps) |p| + 1.5 eps |T_s| + 2 eps |dT_s|   (rotateOnly: (1.6e-6 + 8 eps) |p|)
  // (the sphere-angle bound 8e-7 rad is 1.6e-6 rad of 3-D rotation; the rest as the two-pose
  // transformInterpolated). Far from the origin, shift the points and poses by an offset in
  // double first (Pose::offsetFor), as for the two-pose form. Error(InvalidArgument) for
  // mismatched lengths or layouts, times sharing memory with the output, and the key checks of
  // slerpKeyframes (poses: non-zero finite rotations, translations finite in float).
  // With options.rotation = KeyframeRotation::Spline, R(t) is instead the cubic rotation spline
  // through all K rotations (SciPy RotationSpline: rotationSpline's R(t), the same table
  // segment and fraction, fused in the same kernel), the translation still linear on the
  // spline's segment; its solve errors are rotationSpline's. Error per point then:
  //   <= (4e-6 + 8.5 eps) |p| + 1.5 eps |T_s| + 2 eps |dT_s|   (rotateOnly: (4e-6 + 8 eps) |p|)
  // (the spline's sphere-angle bound 2e-6 rad is 4e-6 rad of 3-D rotation: bounds.hpp's
  // kDeskewSplineRotation).
  void transformInterpolated(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                             std::span<const float> times, PointSpan points,
                             const KeyframeOptions& options = {}, bool rotateOnly = false);
  void transformInterpolated(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                             std::span<const float> times, ConstPointSpan in, PointSpan out,
                             const KeyframeOptions& options = {}, bool rotateOnly = false);
  Future transformInterpolatedAsync(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                    std::span<const float> times, PointSpan points,
                                    const KeyframeOptions& options = {}, bool rotateOnly = false);
  Future transformInterpolatedAsync(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                    std::span<const float> times, ConstPointSpan in, PointSpan out,
                                    const KeyframeOptions& options = {}, bool rotateOnly = false);
  Future slerpKeyframesAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                             std::span<const float> times, std::span<glm::quat> out,
                             const KeyframeOptions& options = {});
  // --- smooth interpolation (vkrot/spline.hpp; src/engine/spline.cpp): SciPy RotationSpline's C2
  // cubic spline through the keyframes (rotation_spline.comp; the angular rates solved on the
  // calling thread in double, O(K)), evaluated at times[i] into each non-empty span of `out`;
  // and GLM's squad (squad_keyframes.comp). Keyframes, query times, OutOfRange (Clamp: every
  // output at the clamped time) and errors as slerpKeyframes; a solve whose fixed-point iteration
  // does not converge is Error(InvalidArgument). Error against the long-double spline of the
  // double keyframes at the float query time: rotation sphere angle <= 2e-6 rad; angular
  // velocity <= 2e-6 W and acceleration <= 2e-6 (W^2 + G), W and G the largest |v'| and |v''| of
  // the rotation-vector cubics at the knots; squad <= 8e-7 rad against glm::squad in double
  // (quat_spline.glsl; measured: the README).
  void rotationSpline(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                      std::span<const float> times, const SplineOutputs& out, const KeyframeOptions& options = {});
  Future rotationSplineAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                             std::span<const float> times, const SplineOutputs& out,
                             const KeyframeOptions& options = {});
  void squadKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                      std::span<const float> times, std::span<glm::quat> out, const KeyframeOptions& options = {});
  Future squadKeyframesAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                             std::span<const float> times, std::span<glm::quat> out,
                             const KeyframeOptions& options = {});

  // --- Rotation maths: reductions, the mean rotation and alignment (vkrot/alignment.hpp;
  // src/engine/reduce.cpp).
  // Each reads its arrays once (see alignment.hpp for the method and the error bounds); an
  // empty input, mismatched sizes, a zero or non-finite quaternion, a non-finite point or a
  // negative weight is Error(InvalidArgument) naming the element.

  // SciPy's Rotation.mean: the weighted chordal L2 mean of q (each normalised); weights empty
  // means all 1, else one non-negative weight per quaternion (not all 0).
  MeanRotation meanRotation(std::span<const glm::quat> q, std::span<const float> weights = {});
  // SciPy 1.10's Rotation.align_vectors(a, b, weights, return_sensitivity=True): the rotation
  // that best maps b onto a (vectors, not centred), its rssd and sensitivity matrix.
  VectorAlignment alignVectors(ConstPointSpan a, ConstPointSpan b, std::span<const float> weights = {});
  // Eigen's umeyama(src, dst, withScaling): dst_i ~ scale R src_i + t, with the RMS residual;
  // centroids in double (each set shifted by its first point before the float terms).
  RigidAlignment umeyama(ConstPointSpan src, ConstPointSpan dst, bool withScaling = false);
  // Asynchronous twins: `result` is written when the future finishes (it and the arrays must
  // outlive the future).
  Future meanRotationAsync(std::span<const glm::quat> q, std::span<const float> weights, MeanRotation& result);
  Future alignVectorsAsync(ConstPointSpan a, ConstPointSpan b, std::span<const float> weights,
                           VectorAlignment& result);
  Future umeyamaAsync(ConstPointSpan src, ConstPointSpan dst, bool withScaling, RigidAlignment& result);

  struct Impl;

 private:
  friend struct EngineAccess;  // tests and bench/vk_probe (src/engine/engine_access.hpp)
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot

VKROT_API_END
