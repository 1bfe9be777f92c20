// The CPU engines a test binary shares (one of each, made on first use), and the quaternion
// factory the tests write their cases with.
#pragma once

#include <glm/gtc/quaternion.hpp>

#include "vkrot/engine.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {

// An engine on `backend` with `threads` worker threads (0: the default).
inline Engine makeEngine(Backend backend, unsigned threads = 0) {
  EngineOptions options;
  options.backend = backend;
  options.threads = threads;
  return Engine(options);
}

// The scalar CPU reference backend (Backend::Cpu), shared by the whole binary.
inline Engine& cpuEngine() {
  static Engine engine = makeEngine(Backend::Cpu);
  return engine;
}

// The SIMD CPU fast path (Backend::CpuFast), shared by the whole binary.
inline Engine& cpuFastEngine() {
  static Engine engine = makeEngine(Backend::CpuFast);
  return engine;
}

// A float quaternion from its components, scalar first (ref::quatFromWxyz).
inline glm::quat q(float w, float x, float y, float z) { return ref::quatFromWxyz(w, x, y, z); }

}  // namespace vkrot::test
