// Compute kernels: which shaders exist, what they bind, and their pipelines.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"
#include "interface.h"

namespace vkrot::gpu {

// The std430 layout of interface.h's block; 128 bytes is the minimum maxPushConstantsSize.
static_assert(sizeof(iface::PushConstants) == 96, "push constants: p0..p4, count, flags, 2 spare");
static_assert(sizeof(iface::PushConstants) <= 128, "beyond the 128 bytes every device offers");
static_assert(offsetof(iface::PushConstants, p0) == 0);
static_assert(offsetof(iface::PushConstants, p1) == 16);
static_assert(offsetof(iface::PushConstants, p2) == 32);
static_assert(offsetof(iface::PushConstants, p3) == 48);
static_assert(offsetof(iface::PushConstants, p4) == 64);
static_assert(offsetof(iface::PushConstants, count) == 80);
static_assert(offsetof(iface::PushConstants, flags) == 84);

// One per .comp file in shaders/.
enum class KernelId : std::uint32_t {
  RotateQuat,           // rotate_quat.comp
  RotateQuatEach,       // rotate_quat_each.comp
  RotateAxisAngle,      // rotate_axis_angle.comp
  RotateAxisAngleEach,  // rotate_axis_angle_each.comp
  SlerpEach,            // slerp_each.comp
  SlerpArc,             // slerp_arc.comp
  ComposeEach,          // compose_each.comp
  ComposeRight,         // compose_right.comp
  TransformRigid,       // transform_rigid.comp
  Deskew,               // deskew.comp
  kCount
};
inline constexpr std::size_t kKernelCount = static_cast<std::size_t>(KernelId::kCount);

// Name and number of storage-buffer bindings (kBindingOut, then kBindingIn0, ...).
struct KernelSpec {
  const char* name;
  std::uint32_t bindings;
};
const KernelSpec& kernelSpec(KernelId id);

// The embedded, build-time validated SPIR-V of a kernel.
std::span<const std::uint32_t> spirv(KernelId id);

// A compute pipeline for one kernel with its specialization constants fixed.
class Kernel {
 public:
  Kernel(const Context& context, const vk::raii::PipelineCache& cache, KernelId id,
         std::uint32_t pointStride, std::uint32_t workgroupSize);

  KernelId id() const { return id_; }
  std::uint32_t bindings() const { return bindings_; }
  std::uint32_t workgroupSize() const { return workgroupSize_; }
  const vk::raii::DescriptorSetLayout& setLayout() const { return setLayout_; }
  const vk::raii::PipelineLayout& layout() const { return layout_; }
  const vk::raii::Pipeline& pipeline() const { return pipeline_; }

 private:
  KernelId id_;
  std::uint32_t bindings_;
  std::uint32_t workgroupSize_;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::ShaderModule module_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace vkrot::gpu
