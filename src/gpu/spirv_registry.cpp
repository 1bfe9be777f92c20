// The only translation unit that includes the generated SPIR-V headers.
#include <array>

#include "compose_each.spv.h"
#include "compose_right.spv.h"
#include "deskew.spv.h"
#include "gpu/kernel.hpp"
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

namespace vkrot::gpu {

namespace {
struct Module {
  KernelId id;
  std::span<const std::uint32_t> spirv;
};
}  // namespace

std::span<const std::uint32_t> spirv(KernelId id) {
  // Entry i must be kernel i (checked below at compile time).
  static constexpr std::array<Module, kKernelCount> kModules{{
      {KernelId::RotateQuat, kRotateQuatSpirv},
      {KernelId::RotateQuatEach, kRotateQuatEachSpirv},
      {KernelId::RotateAxisAngle, kRotateAxisAngleSpirv},
      {KernelId::RotateAxisAngleEach, kRotateAxisAngleEachSpirv},
      {KernelId::SlerpEach, kSlerpEachSpirv},
      {KernelId::SlerpArc, kSlerpArcSpirv},
      {KernelId::ComposeEach, kComposeEachSpirv},
      {KernelId::ComposeRight, kComposeRightSpirv},
      {KernelId::TransformRigid, kTransformRigidSpirv},
      {KernelId::Deskew, kDeskewSpirv},
  }};
  static_assert([] {
    for (std::size_t i = 0; i < kKernelCount; ++i) {
      if (static_cast<std::size_t>(kModules[i].id) != i) return false;
    }
    return true;
  }(), "kModules: one entry per KernelId, in enum order");
  return kModules.at(static_cast<std::size_t>(id)).spirv;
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
