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

std::span<const std::uint32_t> spirv(KernelId id) {
  static const std::array<std::span<const std::uint32_t>, kKernelCount> modules{{
      kRotateQuatSpirv,
      kRotateQuatEachSpirv,
      kRotateAxisAngleSpirv,
      kRotateAxisAngleEachSpirv,
      kSlerpEachSpirv,
      kSlerpArcSpirv,
      kComposeEachSpirv,
      kComposeRightSpirv,
      kTransformRigidSpirv,
      kDeskewSpirv,
  }};
  return modules.at(static_cast<std::size_t>(id));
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
