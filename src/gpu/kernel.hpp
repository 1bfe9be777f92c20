// Compute kernels: which shaders exist, what they bind, and their pipelines.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <type_traits>

#include <vulkan/vulkan_raii.hpp>

#include "gpu/context.hpp"
#include "interface.h"

namespace vkrot::gpu {

// Every kernel: its KernelId, its .comp file, its storage bindings (kBindingOut, then kBindingIn0,
// ...) and its parameter struct from interface.h (NoParams: the header only). The KernelId enum,
// the spec table, the SPIR-V table and ParamsOf<> below all follow from this one list.
#define VKROT_FOR_EACH_KERNEL(X) \
  VKROT_POINT_KERNELS(X)         \
  VKROT_CONVERT_KERNELS(X)       \
  VKROT_TRAJECTORY_KERNELS(X)    \
  VKROT_REDUCE_KERNELS(X)

// The point and quaternion kernels of Engine's first operations.
#define VKROT_POINT_KERNELS(X)                                             \
  X(RotateQuat, rotate_quat, 2, iface::RotateQuatParams)                   \
  X(RotateQuatEach, rotate_quat_each, 3, NoParams)               /* q */   \
  X(RotateAxisAngle, rotate_axis_angle, 2, iface::RotateAxisAngleParams)   \
  X(RotateAxisAngleEach, rotate_axis_angle_each, 3, NoParams)    /* aa */  \
  X(SlerpEach, slerp_each, 4, NoParams)                   /* q0, q1, t */  \
  X(SlerpArc, slerp_arc, 2, iface::SlerpArcParams)               /* t */   \
  X(ComposeEach, compose_each, 3, NoParams)                      /* a, b */ \
  X(ComposeRight, compose_right, 2, iface::ComposeRightParams)   /* a */   \
  X(TransformRigid, transform_rigid, 2, iface::TransformRigidParams)       \
  X(Deskew, deskew, 3, iface::DeskewParams)                      /* tau */

// Rotation maths (Engine's conversion, trajectory and reduction operations), one list per group.
// Batched conversions and element-wise operations (vkrot/convert.hpp).
#define VKROT_CONVERT_KERNELS(X)                                                      \
  X(ConvertRotation, convert_rotation, 2, iface::ConvertParams) /* in0: rotations */ \
  X(QuatPair, quat_pair, 3, iface::PairParams)                  /* in0, in1 */

// Interpolation along a trajectory (vkrot/trajectory.hpp).
#define VKROT_TRAJECTORY_KERNELS(X) \
  X(KeyframeSlerp, keyframe_slerp, 3, iface::KeyframeSlerpParams) /* t, table */ \
  X(DeskewKeyframes, deskew_keyframes, 4, iface::KeyframeSlerpParams) /* points, t, table */ \
  X(RotationSpline, rotation_spline, 3, iface::KeyframeSlerpParams) /* t, table */ \
  X(SquadKeyframes, squad_keyframes, 3, iface::KeyframeSlerpParams) /* t, table */

// Reductions: mean rotation and alignment (vkrot/alignment.hpp).
#define VKROT_REDUCE_KERNELS(X)                                                      \
  X(ReduceMean, reduce_mean, 3, iface::ReduceMeanParams)            /* q, w */       \
  X(ReducePairs, reduce_pairs, 4, iface::ReducePairsParams)         /* a, b, w */

enum class KernelId : std::uint32_t {
#define VKROT_KERNEL_ID(id, file, bindings, params) id,
  VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_ID)
#undef VKROT_KERNEL_ID
  kCount
};
inline constexpr std::size_t kKernelCount = static_cast<std::size_t>(KernelId::kCount);

// A kernel that takes no parameters beyond the header.
struct NoParams {};

// interface.h's structs as std430 lays them out (vec3 at 16-byte alignment, structs rounded to
// 16 bytes): the C++ copies must match byte for byte.
static_assert(sizeof(iface::CallHeader) == 16);
static_assert(offsetof(iface::CallHeader, end) == 0 && offsetof(iface::CallHeader, flags) == 4 &&
              offsetof(iface::CallHeader, base) == 8 && offsetof(iface::CallHeader, baseGroup) == 12);
static_assert(sizeof(iface::RotateQuatParams) == 16);
static_assert(sizeof(iface::RotateAxisAngleParams) == 32 && offsetof(iface::RotateAxisAngleParams, cosAngle) == 12 &&
              offsetof(iface::RotateAxisAngleParams, sinAngle) == 16 &&
              offsetof(iface::RotateAxisAngleParams, oneMinusCos) == 20);
static_assert(sizeof(iface::SlerpArcParams) == 48 && offsetof(iface::SlerpArcParams, b) == 16 &&
              offsetof(iface::SlerpArcParams, omega) == 32 && offsetof(iface::SlerpArcParams, sincOmega) == 36);
static_assert(sizeof(iface::ComposeRightParams) == 16);
static_assert(sizeof(iface::TransformRigidParams) == 32 && offsetof(iface::TransformRigidParams, t) == 16);
static_assert(sizeof(iface::DeskewParams) == 80 && offsetof(iface::DeskewParams, t0) == 48 &&
              offsetof(iface::DeskewParams, dt) == 64);
// Conversions.
static_assert(sizeof(iface::ConvertParams) == 16 && offsetof(iface::ConvertParams, options) == 12);
static_assert(sizeof(iface::PairParams) == 16);
// Reductions.
static_assert(sizeof(iface::ReduceMeanParams) == 16);
static_assert(sizeof(iface::ReducePairsParams) == 32 && offsetof(iface::ReducePairsParams, blockSize) == 12 &&
              offsetof(iface::ReducePairsParams, offsetB) == 16);
// Trajectory kernels.
static_assert(sizeof(iface::KeyframeSlerpParams) == 16 && offsetof(iface::KeyframeSlerpParams, tableStride) == 4);

// The parameter struct of kernel K.
template <KernelId K>
struct KernelParams;
#define VKROT_KERNEL_PARAMS(id, file, bindings, params) \
  template <>                                           \
  struct KernelParams<KernelId::id> {                   \
    using type = params;                                \
  };
VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_PARAMS)
#undef VKROT_KERNEL_PARAMS
template <KernelId K>
using ParamsOf = typename KernelParams<K>::type;
template <KernelId K>
inline constexpr std::uint32_t kParamsBytes =
    std::is_same_v<ParamsOf<K>, NoParams> ? 0u : static_cast<std::uint32_t>(sizeof(ParamsOf<K>));

// The largest parameter struct; 128 bytes is the minimum maxPushConstantsSize.
inline constexpr std::uint32_t kMaxParamsBytes = 80;
#define VKROT_KERNEL_FITS(id, file, bindings, params)                                         \
  static_assert(kParamsBytes<KernelId::id> <= kMaxParamsBytes && kParamsBytes<KernelId::id> % 16 == 0, \
                #file ": parameters beyond the push-constant block, or not whole vec4s");
VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_FITS)
#undef VKROT_KERNEL_FITS
static_assert(sizeof(iface::CallHeader) + kMaxParamsBytes <= 128, "beyond the 128 bytes every device offers");

// One call's push constants: the header and the kernel's parameters as bytes. Filled through
// setParams<K> and read through params<K>, so each kernel's bytes have its struct's meaning.
struct PushBlock {
  iface::CallHeader head{};
  alignas(16) std::array<std::byte, kMaxParamsBytes> params{};
};
template <KernelId K>
void setParams(PushBlock& push, const ParamsOf<K>& p) {
  if constexpr (kParamsBytes<K> > 0) std::memcpy(push.params.data(), &p, kParamsBytes<K>);
}
template <KernelId K>
ParamsOf<K> params(const PushBlock& push) {
  ParamsOf<K> p{};
  if constexpr (kParamsBytes<K> > 0) std::memcpy(&p, push.params.data(), kParamsBytes<K>);
  return p;
}

// Name and number of storage-buffer bindings (kBindingOut, then kBindingIn0, ...).
struct KernelSpec {
  const char* name;
  std::uint32_t bindings;
  std::uint32_t paramsBytes;  // kParamsBytes of its struct: pushed after the header
  const char* paramsName;     // its struct's name in interface.h ("RotateQuatParams"; "NoParams")
};
const KernelSpec& kernelSpec(KernelId id);

// The embedded, build-time validated SPIR-V of a kernel.
std::span<const std::uint32_t> spirv(KernelId id);

// The embedded SPIR-V of a kernel's CPU-device variant (<name>_cpu.comp); empty if it has none.
std::span<const std::uint32_t> cpuSpirv(KernelId id);

// The embedded SPIR-V of a kernel's multi-call variant (<name>.comp with VKROT_MULTI_CALL).
std::span<const std::uint32_t> multiSpirv(KernelId id);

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
  // Multi-call: headers and parameters from the tables at kBindingCalls / kBindingGroupCalls.
  bool multiCall = false;

  std::uint32_t elementsPerInvocation(std::uint32_t pointStride) const {
    return perInvocation[pointStride == 4 ? 1 : 0];
  }
};

// The variant of kernel `id` for a device class: its tuned variant where one exists (and the
// device has what it needs, see Runtime), else the plain kernel. Kernels without an entry in
// kernel.cpp's tuning table simply run their plain form everywhere.
const KernelVariant& kernelVariant(KernelId id, DeviceClass device);
// The multi-call variant of kernel `id` (<name>_multi): one element per lane, like the plain one.
const KernelVariant& multiCallVariant(KernelId id);

// A compute pipeline for one kernel variant with its specialization constants fixed.
class Kernel {
 public:
  Kernel(const Context& context, const vk::raii::PipelineCache& cache,
         const KernelVariant& variant, std::uint32_t pointStride, std::uint32_t workgroupSize);

  KernelId id() const { return variant_->id; }
  const KernelVariant& variant() const { return *variant_; }
  std::uint32_t bindings() const { return bindings_; }  // storage buffers (not counting tables)
  bool multiCall() const { return variant_->multiCall; }
  // Bytes of push constants it reads: the header and its parameters (0 for multi-call ones).
  std::uint32_t pushBytes() const { return pushBytes_; }
  std::uint32_t texelInputs() const { return variant_->texelInputs; }
  std::uint32_t workgroupSize() const { return workgroupSize_; }
  std::uint32_t elementsPerInvocation() const { return perInvocation_; }
  const vk::raii::DescriptorSetLayout& setLayout() const { return setLayout_; }
  const vk::raii::PipelineLayout& layout() const { return layout_; }
  const vk::raii::Pipeline& pipeline() const { return pipeline_; }

 private:
  const KernelVariant* variant_;
  std::uint32_t bindings_;
  std::uint32_t pushBytes_;
  std::uint32_t workgroupSize_;
  std::uint32_t perInvocation_;
  vk::raii::DescriptorSetLayout setLayout_;
  vk::raii::PipelineLayout layout_;
  vk::raii::ShaderModule module_;
  vk::raii::Pipeline pipeline_;
};

}  // namespace vkrot::gpu
