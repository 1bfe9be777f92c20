// Embedding vkrot in a Vulkan program of your own.
//
// This program makes its own instance (with the Khronos validation layer when it is installed,
// and a debug messenger of its own that counts warnings and errors), its own device and queue,
// and a host-visible buffer of points. It lends the device to a vkrot::Engine, records vkrot's
// rotate and then a rigid transform, both in place, into its own command buffer (with the
// barrier the second needs), submits it with its own fence, and checks every point against the
// double-precision reference with the error bound vkrot states. Exit status 0 only when every
// point is within the bound and the validation layer said nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <random>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <vulkan/vulkan_raii.hpp>

#include "vkrot/bounds.hpp"
#include "vkrot/record.hpp"
#include "vkrot/reference.hpp"

namespace {

constexpr std::uint32_t kPoints = 100'003;  // not a multiple of any workgroup size

VKAPI_ATTR VkBool32 VKAPI_CALL countMessage(VkDebugUtilsMessageSeverityFlagBitsEXT,
                                            VkDebugUtilsMessageTypeFlagsEXT,
                                            const VkDebugUtilsMessengerCallbackDataEXT* data, void* count) {
  ++*static_cast<int*>(count);
  std::fprintf(stderr, "validation: %s\n", data && data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;
}

bool hasLayer(const vk::raii::Context& context, std::string_view name) {
  for (const auto& layer : context.enumerateInstanceLayerProperties()) {
    if (name == layer.layerName.data()) return true;
  }
  return false;
}

std::uint32_t memoryType(const vk::raii::PhysicalDevice& gpu, std::uint32_t allowed, vk::MemoryPropertyFlags flags) {
  const auto memory = gpu.getMemoryProperties();
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i) {
    if ((allowed & (1u << i)) && (memory.memoryTypes[i].propertyFlags & flags) == flags) return i;
  }
  throw std::runtime_error("no host-visible, host-coherent memory type");
}

// Writes by one compute dispatch made visible to the next (or to the host, after the fence).
void barrier(const vk::raii::CommandBuffer& cmd, vk::PipelineStageFlags dst, vk::AccessFlags access) {
  const vk::MemoryBarrier memory(vk::AccessFlagBits::eShaderWrite, access);
  cmd.pipelineBarrier(vk::PipelineStageFlagBits::eComputeShader, dst, {}, memory, nullptr, nullptr);
}

int run() {
  int messages = 0;
  vk::raii::Context context;
  const bool validation = hasLayer(context, "VK_LAYER_KHRONOS_validation");
  std::vector<const char*> layers, extensions;
  if (validation) {
    layers.push_back("VK_LAYER_KHRONOS_validation");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  const vk::DebugUtilsMessengerCreateInfoEXT messengerInfo(
      {}, vk::DebugUtilsMessageSeverityFlagBitsEXT::eWarning | vk::DebugUtilsMessageSeverityFlagBitsEXT::eError,
      vk::DebugUtilsMessageTypeFlagBitsEXT::eGeneral | vk::DebugUtilsMessageTypeFlagBitsEXT::eValidation |
          vk::DebugUtilsMessageTypeFlagBitsEXT::ePerformance,
      &countMessage, &messages);
  const vk::ApplicationInfo app("vkrot embed example", 1, nullptr, 0, VK_API_VERSION_1_1);
  vk::raii::Instance instance(context, vk::InstanceCreateInfo({}, &app, layers, extensions,
                                                               validation ? &messengerInfo : nullptr));
  vk::raii::DebugUtilsMessengerEXT messenger =
      validation ? vk::raii::DebugUtilsMessengerEXT(instance, messengerInfo) : vk::raii::DebugUtilsMessengerEXT(nullptr);
  std::printf("validation layer: %s\n", validation ? "on" : "not installed");

  double worst = 0;  // largest error / bound
  {
    // The first device with a compute queue family.
    vk::raii::PhysicalDevices gpus(instance);
    const vk::raii::PhysicalDevice* gpu = nullptr;
    std::uint32_t family = 0;
    for (const auto& candidate : gpus) {
      const auto families = candidate.getQueueFamilyProperties();
      for (std::uint32_t f = 0; f < families.size() && !gpu; ++f) {
        if (families[f].queueFlags & vk::QueueFlagBits::eCompute) gpu = &candidate, family = f;
      }
      if (gpu) break;
    }
    if (!gpu) throw std::runtime_error("no Vulkan device with a compute queue");
    std::printf("device: %s\n", gpu->getProperties().deviceName.data());

    const float priority = 1.0f;
    const vk::DeviceQueueCreateInfo queueInfo({}, family, 1, &priority);
    vk::raii::Device device(*gpu, vk::DeviceCreateInfo({}, queueInfo));
    vk::raii::Queue queue = device.getQueue(family, 0);

    // The application's points, xyzw, in a host-visible buffer it fills itself.
    const vk::DeviceSize bytes = kPoints * sizeof(glm::vec4);
    vk::raii::Buffer buffer(device, vk::BufferCreateInfo({}, bytes, vk::BufferUsageFlagBits::eStorageBuffer));
    const auto requirements = buffer.getMemoryRequirements();
    vk::raii::DeviceMemory memory(
        device, vk::MemoryAllocateInfo(requirements.size,
                                       memoryType(*gpu, requirements.memoryTypeBits,
                                                  vk::MemoryPropertyFlagBits::eHostVisible |
                                                      vk::MemoryPropertyFlagBits::eHostCoherent)));
    buffer.bindMemory(*memory, 0);
    auto* points = static_cast<glm::vec4*>(memory.mapMemory(0, bytes));
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coordinate(-100.0f, 100.0f);
    std::vector<glm::vec4> input(kPoints);
    for (auto& p : input) p = {coordinate(rng), coordinate(rng), coordinate(rng), 1.0f};
    std::memcpy(points, input.data(), bytes);  // coherent: the submission makes it visible

    // vkrot on this device: it borrows the handles and destroys none of them.
    const glm::quat q = vkrot::ref::quatFromWxyz(0.9f, 0.1f, -0.3f, 0.3f);  // normalised by vkrot
    const vkrot::Pose pose = vkrot::Pose::fromRotation(vkrot::ref::quatFromWxyz(0.5, 0.5, 0.5, 0.5), {1.5, -2.0, 10.0});
    {
      vkrot::ExternalDevice external;
      external.instance = *instance;
      external.physicalDevice = **gpu;
      external.device = *device;
      external.queueFamily = family;
      external.queueIndex = 0;
      external.getInstanceProcAddr = context.getDispatcher()->vkGetInstanceProcAddr;
      vkrot::Engine engine(external);
      vkrot::Recorder recorder(engine);

      vk::raii::CommandPool pool(device, vk::CommandPoolCreateInfo({}, family));
      vk::raii::CommandBuffers commands(device, vk::CommandBufferAllocateInfo(*pool, vk::CommandBufferLevel::ePrimary, 1));
      const vk::raii::CommandBuffer& cmd = commands[0];
      cmd.begin(vk::CommandBufferBeginInfo(vk::CommandBufferUsageFlagBits::eOneTimeSubmit));
      const vkrot::BufferRef all{*buffer, 0};
      recorder.record(*cmd, vkrot::op::Rotate{q, all, all, kPoints});
      // The transform reads what the rotate wrote, and rewrites it.
      barrier(cmd, vk::PipelineStageFlagBits::eComputeShader, vk::AccessFlagBits::eShaderRead | vk::AccessFlagBits::eShaderWrite);
      recorder.record(*cmd, vkrot::op::Transform{pose, all, all, kPoints});
      // The host reads the results after the fence.
      barrier(cmd, vk::PipelineStageFlagBits::eHost, vk::AccessFlagBits::eHostRead);
      cmd.end();

      vk::raii::Fence fence(device, vk::FenceCreateInfo());
      queue.submit(vk::SubmitInfo({}, {}, *cmd), *fence);
      if (device.waitForFences(*fence, VK_TRUE, UINT64_MAX) != vk::Result::eSuccess) {
        throw std::runtime_error("waiting for the fence failed");
      }
      // The fence has signalled: the recorder's descriptor sets could be reset() and reused now.
    }

    // Each point against R_pose (R_q p) + t in double. Bound: the rotate's 8 eps |p|, then the
    // transform's 8 eps |p'| + eps |t| on a p' with |p'| <= (1 + 8 eps) |p|.
    const double eps = vkrot::bounds::kEps, kRotate = vkrot::bounds::kRotateEps;
    const double t = glm::length(pose.translation);
    const glm::dquat qd(q);
    for (std::uint32_t i = 0; i < kPoints; ++i) {
      const glm::dvec3 p(input[i]);
      const glm::dvec3 expected = pose.apply(vkrot::ref::rotate(qd, p));
      const double length = glm::length(p);
      const double bound = kRotate * eps * length + kRotate * eps * (1 + kRotate * eps) * length +
                           vkrot::bounds::kRigidTranslationEps * eps * t;
      const double error = glm::length(glm::dvec3(glm::vec3(points[i])) - expected);
      if (!(error <= bound) || points[i].w != input[i].w) {
        std::fprintf(stderr, "point %u: got (%g, %g, %g, %g), expected (%g, %g, %g, 1), error %g > bound %g\n", i,
                     points[i].x, points[i].y, points[i].z, points[i].w, expected.x, expected.y, expected.z, error, bound);
        return 1;
      }
      if (bound > 0) worst = std::max(worst, error / bound);
    }
    memory.unmapMemory();
  }  // the device is destroyed here (after every vkrot object on it)

  if (messages > 0) {
    std::fprintf(stderr, "%d validation message(s)\n", messages);
    return 1;
  }
  std::printf("%u points rotated and transformed in the application's command buffer; largest error %.3f of the bound\n",
              kPoints, worst);
  return 0;
}

}  // namespace

int main() {
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed example: %s\n", e.what());
    return 1;
  }
}
