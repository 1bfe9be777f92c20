// vkrot::Recorder: records vkrot's kernels into the caller's own command buffers, over ranges of
// the caller's own VkBuffers, on an Engine built on the caller's device (Engine(ExternalDevice)).
// vkrot submits nothing and copies nothing; the caller submits and synchronises.
//
//   vkrot::Engine engine(vkrot::ExternalDevice{instance, physicalDevice, device, family, 0});
//   vkrot::Recorder recorder(engine);
//   recorder.record(cmd, vkrot::op::Rotate{q, {points, 0}, {points, 0}, n});  // in place
//   ... submit cmd, wait for it ...
//   recorder.reset();  // its descriptor sets are free for the next recording
//
// What one record() call puts into the command buffer: vkCmdBindPipeline (compute),
// vkCmdBindDescriptorSets (set 0), vkCmdPushConstants and vkCmdDispatch, once per chunk (a call
// larger than maxStorageBufferRange or maxComputeWorkGroupCount allows in one dispatch is split).
// It records NO barrier: the chunks of one call touch disjoint elements of every buffer, and an
// element computed in place is read and written by the same invocation, so none is needed
// inside a call. Afterwards the command buffer's compute pipeline, descriptor set 0 and push
// constants are vkrot's: bind your own again before your next dispatch.
//
// Barriers the caller records (vkCmdPipelineBarrier, or the sync2 equivalent):
//   * before a call: the writes that produced its inputs (a copy, a host write, your shaders)
//     made available and visible to VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT with
//     VK_ACCESS_SHADER_READ_BIT, and earlier accesses to its output range ordered before
//     COMPUTE_SHADER with VK_ACCESS_SHADER_WRITE_BIT (write-after-read/write). Host writes to
//     HOST_COHERENT memory before vkQueueSubmit need no barrier (the submission makes them
//     visible);
//   * between two record() calls where the second reads or rewrites what the first wrote (a
//     chain, e.g. rotate then transform in place): COMPUTE_SHADER / SHADER_WRITE ->
//     COMPUTE_SHADER / SHADER_READ | SHADER_WRITE. Calls on disjoint ranges need none;
//   * after a call: COMPUTE_SHADER / SHADER_WRITE -> whatever consumes the output (e.g.
//     VERTEX_INPUT / VERTEX_ATTRIBUTE_READ, TRANSFER / TRANSFER_READ, or HOST / HOST_READ before
//     mapping it, with a fence wait).
//
// Lifetime: the descriptor sets a call allocates come from this Recorder's pools and stay
// valid until reset() or the Recorder's destruction. Keep the Recorder (and its Engine) alive
// and do not reset() it until every command buffer recorded with it since the last reset() has
// finished executing (its fence signalled, or vkQueueWaitIdle), or has been reset or freed
// without being submitted. Use one Recorder per frame in flight (or per command buffer) and
// reset it when that frame's fence has signalled.
//
// Threads: a Recorder is used by one thread at a time (like a VkCommandPool); several
// Recorders on one Engine may record on different threads at once. The command buffer must be
// in the recording state, outside a render pass, from a pool of a queue family with compute.
//
// Validation, before anything is recorded (Error(Kind::InvalidArgument), nothing recorded): the
// same checks as the host-array methods (counts of elements that must match, uniform
// parameters, in place = the same BufferRef, never a partial overlap of ranges of one buffer),
// and per BufferRef: a buffer that is not VK_NULL_HANDLE, an offset that is a multiple of the
// device's minStorageBufferOffsetAlignment and of the element's alignment (BufferRef), and a
// range that does not run past the buffer's memory requirements (vkGetBufferMemoryRequirements:
// a range within that size but past the buffer's own size is not caught). Error(Kind::Vulkan)
// when a pipeline or descriptor sets cannot be made; those are made before the first command
// is recorded, so a failed call records nothing either.
#pragma once

#include <cstddef>
#include <memory>

#include <vulkan/vulkan_core.h>

#include "vkrot/engine.hpp"
#include "vkrot/export.hpp"
#include "vkrot/external.hpp"
#include "vkrot/pose.hpp"

VKROT_API_BEGIN
namespace vkrot {

// How points are stored in a buffer: packed xyz (12 bytes) or xyzw (16 bytes, w copied through).
enum class PointLayout { Xyz, Xyzw };

// The operations, one struct per host-array method of Engine (same parameters, same meaning,
// same error bounds); `count` elements of every buffer. In place: out equal to in.
namespace op {
// Engine::rotate(q, in, out).
struct Rotate {
  glm::quat q;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
};
// Engine::rotate(span of q, in, out): point i by q[i] (quaternions, 16 bytes each).
struct RotateEach {
  BufferRef q;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
};
// Engine::rotateAxisAngle(axis, angle, in, out).
struct RotateAxisAngle {
  glm::dvec3 axis;
  double angle = 0;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
};
// Engine::rotateAxisAngle(span of axis-angles, in, out): vec4 (axis xyz, angle) per point.
struct RotateAxisAngleEach {
  BufferRef axisAngle;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
};
// Engine::transform(pose, in, out).
struct Transform {
  Pose pose;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
};
// Engine::transformInterpolated(start, end, tau, in, out, rotateOnly): tau is floats.
struct TransformInterpolated {
  Pose start, end;
  BufferRef tau;
  BufferRef in, out;
  std::size_t count = 0;
  PointLayout layout = PointLayout::Xyzw;
  bool rotateOnly = false;
};
// Engine::slerp(q0, q1, t, out, path): quaternions q0, q1, out; floats t.
struct Slerp {
  BufferRef q0, q1, t, out;
  std::size_t count = 0;
  SlerpPath path = SlerpPath::Shortest;
};
// Engine::slerp(q0, q1, t, out, path) for one pair of endpoints.
struct SlerpArc {
  glm::quat q0, q1;
  BufferRef t, out;
  std::size_t count = 0;
  SlerpPath path = SlerpPath::Shortest;
};
// Engine::compose(a, b, out): out[i] = a[i]·b[i].
struct Compose {
  BufferRef a, b, out;
  std::size_t count = 0;
};
// Engine::compose(a, b, out) for one b: out[i] = a[i]·b.
struct ComposeRight {
  BufferRef a;
  glm::quat b;
  BufferRef out;
  std::size_t count = 0;
};
}  // namespace op

class Recorder {
 public:
  // Error(Kind::InvalidArgument) unless `engine` is a Vulkan Engine built on an external device
  // (Engine(ExternalDevice)): the caller must own the device its command buffers belong to.
  explicit Recorder(Engine& engine);
  ~Recorder();
  Recorder(Recorder&&) noexcept;
  Recorder& operator=(Recorder&&) noexcept;

  // Records the operation into `commands` (see the header comment for barriers and lifetime).
  void record(VkCommandBuffer commands, const op::Rotate& op);
  void record(VkCommandBuffer commands, const op::RotateEach& op);
  void record(VkCommandBuffer commands, const op::RotateAxisAngle& op);
  void record(VkCommandBuffer commands, const op::RotateAxisAngleEach& op);
  void record(VkCommandBuffer commands, const op::Transform& op);
  void record(VkCommandBuffer commands, const op::TransformInterpolated& op);
  void record(VkCommandBuffer commands, const op::Slerp& op);
  void record(VkCommandBuffer commands, const op::SlerpArc& op);
  void record(VkCommandBuffer commands, const op::Compose& op);
  void record(VkCommandBuffer commands, const op::ComposeRight& op);

  // Every command buffer recorded since the last reset() has finished executing (or will never
  // be submitted): frees the descriptor sets those recordings use, for the next ones.
  void reset();

  // Dispatches recorded since the last reset() (one per chunk); for tests.
  std::size_t dispatches() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkrot

VKROT_API_END
