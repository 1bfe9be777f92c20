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

// The embedded SPIR-V of a kernel's CPU-device variant (<name>_cpu.comp); empty if it has none.
std::span<const std::uint32_t> cpuSpirv(KernelId id);

// Which family of kernel variants suits a device.
enum class DeviceClass {
  Gpu,  // discrete, integrated, virtual GPUs: the plain kernels, one element per lane (coalesced)
  Cpu,  // VkPhysicalDeviceType CPU (lavapipe): the *_cpu variants, where a kernel has one
};

// One compiled form of a kernel and how it is dispatched.
struct KernelVariant {
  KernelId id{};
  const char* name = "";  // the .comp file's name: "rotate_quat", "rotate_quat_cpu"
  std::span<const std::uint32_t> spirv;
  // Inputs in0 .. in(texelInputs - 1) are also bound as RGBA32F uniform texel buffers at
  // kBindingTexelIn0 + k, over the same ranges as their storage buffers.
  std::uint32_t texelInputs = 0;
  // Elements per invocation (kSpecPointsPerInvocation) for point stride 3 and 4. Above 1, a
  // dispatch's count must be a multiple of it (the remainder goes to the plain kernel).
  std::uint32_t perInvocation[2] = {1, 1};
  std::uint32_t workgroupSize = iface::kDefaultWorkgroupSize;  // unless the engine sets one

  std::uint32_t elementsPerInvocation(std::uint32_t pointStride) const {
    return perInvocation[pointStride == 4 ? 1 : 0];
  }
};

// The variant of kernel `id` for a device class: its tuned variant where one exists (and the
// device has what it needs, see Runtime), else the plain kernel. Kernels without an entry in
// kernel.cpp's tuning table simply run their plain form everywhere.
const KernelVariant& kernelVariant(KernelId id, DeviceClass device);

// A compute pipeline for one kernel variant with its specialization constants fixed.
class Kernel {
 public:
  Kernel(const Context& context, const vk::raii::PipelineCache& cache,
         const KernelVariant& variant, std::uint32_t pointStride, std::uint32_t workgroupSize);

  KernelId id() const { return variant_->id; }
  const KernelVariant& variant() const { return *variant_; }
  std::uint32_t bindings() const { return bindings_; }  // storage buffers
  std::uint32_t texelInputs() const { return variant_->texelInputs; }
  std::uint32_t workgroupSize() const { return workgroupSize_; }
  std::uint32_t elementsPerInvocation() const { return perInvocation_; }
  const vk::raii::DescriptorSetLayout& setLayout() const { return setLayout_; }
  const vk::raii::PipelineLayout& layout() const { return layout_; }
  const vk::raii::Pipeline& pipeline() const { return pipeline_; }

 private:
  const KernelVariant* variant_;
  std::uint32_t bindings_;
  std::uint32_t workgroupSize_;
  std::uint32_t perInvocation_;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::ShaderModule module_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace vkrot::gpu
