// Access to an Engine's Vulkan runtime for vkrot's own tests and bench/vk_probe: which variant
// and memory path the last call took, the pipeline cache. Not part of the public API.
#pragma once

#include "gpu/runtime.hpp"
#include "vkrot/engine.hpp"

namespace vkrot {

struct EngineAccess {
  // nullptr for Backend::Cpu.
  static gpu::Runtime* runtime(Engine& engine);
};

}  // namespace vkrot
