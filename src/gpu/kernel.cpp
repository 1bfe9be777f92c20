#include "gpu/kernel.hpp"

#include <array>
#include <string>
#include <vector>

namespace vkrot::gpu {
namespace {

// "iface::RotateQuatParams" -> "RotateQuatParams".
constexpr const char* unqualified(const char* name) {
  const char* last = name;
  for (const char* p = name; *p; ++p) {
    if (*p == ':') last = p + 1;
  }
  return last;
}

constexpr std::array<KernelSpec, kKernelCount> kSpecs{{
#define VKROT_KERNEL_SPEC(id, file, bindings, params) \
  {#file, bindings, kParamsBytes<KernelId::id>, unqualified(#params)},
    VKROT_FOR_EACH_KERNEL(VKROT_KERNEL_SPEC)
#undef VKROT_KERNEL_SPEC
}};
static_assert([] {
  for (const auto& spec : kSpecs) {
    if (spec.bindings < 2 || spec.bindings > iface::kMaxBindings) return false;
  }
  return true;
}(), "VKROT_FOR_EACH_KERNEL: 2..kMaxBindings storage bindings per kernel");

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
  std::array<std::string, kKernelCount> cpuNames, multiNames;
  std::array<KernelVariant, kKernelCount> gpu, cpu, multi;

  VariantTables() {
    for (std::size_t i = 0; i < kKernelCount; ++i) {
      const auto id = static_cast<KernelId>(i);
      gpu[i] = KernelVariant{id, kSpecs[i].name, spirv(id)};
      cpu[i] = gpu[i];
      multiNames[i] = std::string(kSpecs[i].name) + "_multi";
      multi[i] = KernelVariant{id, multiNames[i].c_str(), multiSpirv(id)};
      multi[i].multiCall = true;
    }
    for (const auto& t : kCpuTunings) {
      const auto i = static_cast<std::size_t>(t.id);
      if (cpuSpirv(t.id).empty()) continue;
      cpuNames[i] = std::string(kSpecs[i].name) + "_cpu";
      cpu[i] = KernelVariant{t.id, cpuNames[i].c_str(), cpuSpirv(t.id), t.texelInputs,
                             {t.perInvocation[0], t.perInvocation[1]}, t.workgroupSize};
    }
  }
};

vk::raii::DescriptorSetLayout makeSetLayout(const vk::raii::Device& device, std::uint32_t n,
                                            std::uint32_t texelInputs, bool multiCall) {
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (std::uint32_t b = 0; b < n; ++b) {
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1,
                          vk::ShaderStageFlagBits::eCompute);
  }
  if (multiCall) {
    for (std::uint32_t b : {iface::kBindingCalls, iface::kBindingGroupCalls}) {
      bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1, vk::ShaderStageFlagBits::eCompute);
    }
  }
  for (std::uint32_t t = 0; t < texelInputs; ++t) {
    bindings.emplace_back(iface::kBindingTexelIn0 + t, vk::DescriptorType::eUniformTexelBuffer, 1,
                          vk::ShaderStageFlagBits::eCompute);
  }
  return vk::raii::DescriptorSetLayout(device, vk::DescriptorSetLayoutCreateInfo({}, bindings));
}

vk::raii::PipelineLayout makeLayout(const vk::raii::Device& device,
                                    const vk::raii::DescriptorSetLayout& setLayout, std::uint32_t pushBytes) {
  const vk::PushConstantRange range(vk::ShaderStageFlagBits::eCompute, 0, pushBytes);
  const vk::DescriptorSetLayout set = *setLayout;
  return vk::raii::PipelineLayout(device, vk::PipelineLayoutCreateInfo({}, 1, &set, pushBytes ? 1u : 0u, &range));
}

}  // namespace

const KernelSpec& kernelSpec(KernelId id) { return kSpecs.at(static_cast<std::size_t>(id)); }

namespace {
const VariantTables& variantTables() {
  static const VariantTables tables;
  return tables;
}
}  // namespace

const KernelVariant& kernelVariant(KernelId id, DeviceClass device) {
  const auto i = static_cast<std::size_t>(id);
  return device == DeviceClass::Cpu ? variantTables().cpu.at(i) : variantTables().gpu.at(i);
}

const KernelVariant& multiCallVariant(KernelId id) { return variantTables().multi.at(static_cast<std::size_t>(id)); }

Kernel::Kernel(const Context& context, const vk::raii::PipelineCache& cache,
               const KernelVariant& variant, std::uint32_t pointStride, std::uint32_t workgroupSize)
    : variant_(&variant),
      bindings_(kernelSpec(variant.id).bindings),
      pushBytes_(variant.multiCall ? 0u
                                   : static_cast<std::uint32_t>(sizeof(iface::CallHeader)) +
                                         kernelSpec(variant.id).paramsBytes),
      workgroupSize_(workgroupSize),
      perInvocation_(variant.elementsPerInvocation(pointStride)),
      setLayout_(makeSetLayout(context.device(), bindings_, variant.texelInputs, variant.multiCall)),
      layout_(makeLayout(context.device(), setLayout_, pushBytes_)),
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
