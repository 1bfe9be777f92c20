#include "gpu/kernel.hpp"

#include <array>
#include <vector>

namespace vkrot::gpu {
namespace {

constexpr std::array<KernelSpec, kKernelCount> kSpecs{{
    {"rotate_quat", 2},
    {"rotate_quat_each", 3},
    {"rotate_axis_angle", 2},
    {"rotate_axis_angle_each", 3},
    {"slerp_each", 4},
    {"slerp_arc", 2},
    {"compose_each", 3},
    {"compose_right", 2},
    {"transform_rigid", 2},
    {"deskew", 3},
}};

vk::raii::DescriptorSetLayout makeSetLayout(const vk::raii::Device& device, std::uint32_t n) {
  std::vector<vk::DescriptorSetLayoutBinding> bindings;
  for (std::uint32_t b = 0; b < n; ++b) {
    bindings.emplace_back(b, vk::DescriptorType::eStorageBuffer, 1,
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

const KernelSpec& kernelSpec(KernelId id) { return kSpecs.at(static_cast<std::size_t>(id)); }

Kernel::Kernel(const Context& context, const vk::raii::PipelineCache& cache, KernelId id,
               std::uint32_t pointStride, std::uint32_t workgroupSize)
    : id_(id),
      bindings_(kernelSpec(id).bindings),
      workgroupSize_(workgroupSize),
      setLayout_(makeSetLayout(context.device(), bindings_)),
      layout_(makeLayout(context.device(), setLayout_)),
      module_(context.device(),
              vk::ShaderModuleCreateInfo({}, spirv(id).size_bytes(), spirv(id).data())),
      pipeline_(nullptr) {
  const std::array<std::uint32_t, 2> values{workgroupSize, pointStride};
  const std::array<vk::SpecializationMapEntry, 2> entries{
      vk::SpecializationMapEntry(iface::kSpecWorkgroupSize, 0, sizeof(std::uint32_t)),
      vk::SpecializationMapEntry(iface::kSpecPointStride, sizeof(std::uint32_t),
                                 sizeof(std::uint32_t))};
  const vk::SpecializationInfo specialization(entries.size(), entries.data(), sizeof(values),
                                              values.data());
  const vk::PipelineShaderStageCreateInfo stage({}, vk::ShaderStageFlagBits::eCompute, *module_,
                                                "main", &specialization);
  pipeline_ = vk::raii::Pipeline(context.device(), cache,
                                 vk::ComputePipelineCreateInfo({}, stage, *layout_));
}

}  // namespace vkrot::gpu
