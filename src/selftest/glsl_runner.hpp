// Runs selftest_glsl.comp, one GLSL library function or driver builtin per dispatch, on a Vulkan
// device of vkrot's own choosing (gpu::Context: the same selection and checks as an Engine).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include "vkrot/device.hpp"

namespace vkrot::selftest {

class GlslRunner {
 public:
  // Throws Error(Kind::NoDevice) as Engine does for a selector that matches nothing.
  explicit GlslRunner(const std::string& device);
  ~GlslRunner();
  GlslRunner(const GlslRunner&) = delete;
  GlslRunner& operator=(const GlslRunner&) = delete;

  const DeviceInfo& device() const;
  // Runs function `func` (selftest_interface.h) on inputs.size() / 4 cases; returns their
  // outputs (3 vec4 per case). `seconds`: the fastest of three runs, submit to fence.
  std::vector<glm::vec4> run(std::uint32_t func, std::span<const glm::vec4> inputs,
                             std::span<const glm::vec2> keys, double& seconds);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace vkrot::selftest
