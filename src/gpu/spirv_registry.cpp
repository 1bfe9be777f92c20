// The only translation unit that includes the generated SPIR-V headers: each kernel of
// VKROT_FOR_EACH_KERNEL has <file>.spv.h and <file>_multi.spv.h (k<Id>Spirv, k<Id>MultiSpirv).
#include "gpu/kernel.hpp"

#include <array>

#include "compose_each_multi.spv.h"
#include "compose_right_multi.spv.h"
#include "deskew_multi.spv.h"
#include "rotate_axis_angle_multi.spv.h"
#include "rotate_axis_angle_each_multi.spv.h"
#include "rotate_quat_multi.spv.h"
#include "rotate_quat_each_multi.spv.h"
#include "slerp_arc_multi.spv.h"
#include "slerp_each_multi.spv.h"
#include "transform_rigid_multi.spv.h"

#include "compose_each.spv.h"
#include "compose_right.spv.h"
#include "deskew.spv.h"
#include "rotate_axis_angle.spv.h"
#include "rotate_axis_angle_cpu.spv.h"
#include "rotate_axis_angle_each.spv.h"
#include "rotate_axis_angle_each_cpu.spv.h"
#include "rotate_quat.spv.h"
#include "rotate_quat_cpu.spv.h"
#include "rotate_quat_each.spv.h"
#include "rotate_quat_each_cpu.spv.h"
#include "slerp_arc.spv.h"
#include "slerp_each.spv.h"
#include "transform_rigid.spv.h"

// Rotation maths: conversions (<file>.spv.h and <file>_multi.spv.h of VKROT_CONVERT_KERNELS).
#include "convert_rotation.spv.h"
#include "convert_rotation_multi.spv.h"
#include "quat_pair.spv.h"
#include "quat_pair_multi.spv.h"

// Rotation maths: trajectories (VKROT_TRAJECTORY_KERNELS).
#include "keyframe_slerp.spv.h"
#include "keyframe_slerp_multi.spv.h"
#include "deskew_keyframes.spv.h"
#include "deskew_keyframes_multi.spv.h"
#include "rotation_spline.spv.h"
#include "rotation_spline_multi.spv.h"
#include "squad_keyframes.spv.h"
#include "squad_keyframes_multi.spv.h"

// Rotation maths: reductions (VKROT_REDUCE_KERNELS).
#include "reduce_mean.spv.h"
#include "reduce_mean_multi.spv.h"
#include "reduce_pairs.spv.h"
#include "reduce_pairs_multi.spv.h"

namespace vkrot::gpu {

std::span<const std::uint32_t> spirv(KernelId id) {
  static constexpr std::array<std::span<const std::uint32_t>, kKernelCount> kModules{{
#define VKROT_KERNEL_SPIRV(id, file, bindings, params) k##id##Spirv,
      VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_SPIRV)
#undef VKROT_KERNEL_SPIRV
  }};
  return kModules.at(static_cast<std::size_t>(id));
}

std::span<const std::uint32_t> multiSpirv(KernelId id) {
  static constexpr std::array<std::span<const std::uint32_t>, kKernelCount> kModules{{
#define VKROT_KERNEL_SPIRV(id, file, bindings, params) k##id##MultiSpirv,
      VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_SPIRV)
#undef VKROT_KERNEL_SPIRV
  }};
  return kModules.at(static_cast<std::size_t>(id));
}

std::span<const std::uint32_t> cpuSpirv(KernelId id) {
  switch (id) {
    case KernelId::RotateQuat: return kRotateQuatCpuSpirv;
    case KernelId::RotateQuatEach: return kRotateQuatEachCpuSpirv;
    case KernelId::RotateAxisAngle: return kRotateAxisAngleCpuSpirv;
    case KernelId::RotateAxisAngleEach: return kRotateAxisAngleEachCpuSpirv;
    default: return {};
  }
}

}  // namespace vkrot::gpu
