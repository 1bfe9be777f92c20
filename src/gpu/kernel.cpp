#include "gpu/kernel.hpp"

#include <array>
#include <string>
#include <vector>

namespace vkrot::gpu {
namespace {

// Each kernel's entry names its KernelId; the static_assert below checks that entry i is
// kernel i, so the table cannot drift from the enum.
struct SpecEntry {
  KernelId id;
  KernelSpec spec;
};
constexpr std::array<SpecEntry, kKernelCount> kSpecEntries{{
    {KernelId::RotateQuat, {"rotate_quat", 2}},                    // out, points
    {KernelId::RotateQuatEach, {"rotate_quat_each", 3}},           // out, points, q
    {KernelId::RotateAxisAngle, {"rotate_axis_angle", 2}},         // out, points
    {KernelId::RotateAxisAngleEach, {"rotate_axis_angle_each", 3}},  // out, points, axis-angle
    {KernelId::SlerpEach, {"slerp_each", 4}},                      // out, q0, q1, t
    {KernelId::SlerpArc, {"slerp_arc", 2}},                        // out, t
    {KernelId::ComposeEach, {"compose_each", 3}},                  // out, a, b
    {KernelId::ComposeRight, {"compose_right", 2}},                // out, a
    {KernelId::TransformRigid, {"transform_rigid", 2}},            // out, points
    {KernelId::Deskew, {"deskew", 3}},                             // out, points, tau
}};
constexpr bool specsInEnumOrder() {
  for (std::size_t i = 0; i < kKernelCount; ++i) {
    if (static_cast<std::size_t>(kSpecEntries[i].id) != i) return false;
    if (kSpecEntries[i].spec.bindings < 2 || kSpecEntries[i].spec.bindings > iface::kMaxBindings) return false;
  }
  return true;
}
static_assert(specsInEnumOrder(), "kSpecEntries: one entry per KernelId, in enum order, 2..kMaxBindings bindings");

// The kernels that have a CPU-device variant (<name>_cpu.comp, shaders/cpu_point_kernel.glsl):
// how many inputs it reads as texels, points per invocation for packed xyz and xyzw (whole
// texels, whole 32-byte stores), and its workgroup size. Measured with bench/vk_probe: 256
// invocations per workgroup beat 64 by ~10% on lavapipe (fewer workgroups to hand out to the
// threads), 8 resp. 4 points per invocation beat 2 (fewer, wider accesses).
struct CpuTuning {
  KernelId id;
  std::uint32_t texelInputs;
  std::uint32_t perInvocation[2];
  std::uint32_t workgroupSize;
};
constexpr CpuTuning kCpuTunings[] = {
    {KernelId::RotateQuat, 1, {8, 4}, 256},
    {KernelId::RotateQuatEach, 2, {8, 4}, 256},
    {KernelId::RotateAxisAngle, 1, {8, 4}, 256},
    {KernelId::RotateAxisAngleEach, 2, {8, 4}, 256},
};

struct VariantTables {
  std::array<std::string, kKernelCount> cpuNames;
  std::array<KernelVariant, kKernelCount> gpu, cpu;

  VariantTables() {
    for (std::size_t i = 0; i < kKernelCount; ++i) {
      const auto id = static_cast<KernelId>(i);
      gpu[i] = KernelVariant{id, kSpecEntries[i].spec.name, spirv(id)};
      cpu[i] = gpu[i];
    }
    for (const auto& t : kCpuTunings) {
      const auto i = static_cast<std::size_t>(t.id);
      if (cpuSpirv(t.id).empty()) continue;
      cpuNames[i] = std::string(kSpecEntries[i].spec.name) + "_cpu";
      cpu[i] = KernelVariant{t.id, cpuNames[i].c_str(), cpuSpirv(t.id), t.texelInputs,
                             {t.perInvocation[0], t.perInvocation[1]}, t.workgroupSize};
    }
  }
};

vk::raii::DescriptorSetLayout makeSetLayout(const vk::raii::Device& device, std::uint32_t n,
                                            std::uint32_t texelInputs) {
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (std::uint32_t b = 0; b < n; ++b) {
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1,
                          vk::ShaderStageFlagBits::eCompute);
  }
  for (std::uint32_t t = 0; t < texelInputs; ++t) {
    bindings.emplace_back(iface::kBindingTexelIn0 + t, vk::DescriptorType::eUniformTexelBuffer, 1,
                          vk::ShaderStageFlagBits::eCompute);
  }
  return vk::raii::DescriptorSetLayout(device, vk::DescriptorSetLayoutCreateInfo({}, bindings));
}

vk::raii::PipelineLayout makeLayout(const vk::raii::Device& device,
                                    const vk::raii::DescriptorSetLayout& setLayout) {
  const vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0,
                                    sizeof(iface::PushConstants));
  const vk::DescriptorSetLayout set = *setLayout;
  return vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo({}, set, range));
}

}  // namespace

const KernelSpec& kernelSpec(KernelId id) { return kSpecEntries.at(static_cast<std::size_t>(id)).spec; }

const KernelVariant& kernelVariant(KernelId id, DeviceClass device) {
  static const VariantTables tables;
  const auto i = static_cast<std::size_t>(id);
  return device == DeviceClass::Cpu ? tables.cpu.at(i) : tables.gpu.at(i);
}

Kernel::Kernel(const Context& context, const vk::raii::PipelineCache& cache,
               const KernelVariant& variant, std::uint32_t pointStride, std::uint32_t workgroupSize)
    : variant_(&variant),
      bindings_(kernelSpec(variant.id).bindings),
      workgroupSize_(workgroupSize),
      perInvocation_(variant.elementsPerInvocation(pointStride)),
      setLayout_(makeSetLayout(context.device(), bindings_, variant.texelInputs)),
      layout_(makeLayout(context.device(), setLayout_)),
      module_(context.device(),
              vk::ShaderModuleCreateInfo({}, variant.spirv.size_bytes(), variant.spirv.data())),
      pipeline_(nullptr) {
  // Constants a kernel does not declare are ignored (the plain kernels have no points per
  // invocation).
  const std::array<std::uint32_t, 3> values{workgroupSize, pointStride, perInvocation_};
  const std::array<vk::SpecializationMapEntry, 3> entries{
      vk::SpecializationMapEntry(iface::kSpecWorkgroupSize, 0, sizeof(std::uint32_t)),
      vk::SpecializationMapEntry(iface::kSpecPointStride, sizeof(std::uint32_t),
                                 sizeof(std::uint32_t)),
      vk::SpecializationMapEntry(iface::kSpecPointsPerInvocation, 2 * sizeof(std::uint32_t),
                                 sizeof(std::uint32_t))};
  const vk::SpecializationInfo specialization(entries.size(), entries.data(), sizeof(values),
                                              values.data());
  const vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *module_,
                                                "main", &specialization);
  pipeline_ = vk::raii::Pipeline(context.device(), cache,
                                 vk::ComputePipelineCreateInfo({}, stage, *layout_));
}

}  // namespace vkrot::gpu
