// The one interface every engine backend implements (Vulkan, CpuFast, Cpu): run one validated
// operation, described as a gpu::Dispatch (the kernel, its parameters in the push-constant slots
// shaders/interface.h names, and its arrays). Engine validates and prepares the call; the
// backend only runs it, so engine.cpp never asks which backend it has.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "gpu/runtime.hpp"
#include "vkrot/engine.hpp"

namespace vkrot::engine {

class ExecBackend {
 public:
  virtual ~ExecBackend() = default;
  // Runs `d` over all its elements. Thread-safe: any number of threads may call it at once.
  virtual void run(const gpu::Dispatch& d) = 0;
  // "Vulkan: <device> (<type>, <driver>)", "CPU reference (scalar)", "CPU fast path (...)".
  virtual std::string describe() const = 0;
  // The device in use, or nullptr.
  virtual const DeviceInfo* device() const { return nullptr; }
  // The Vulkan runtime, or nullptr (tests, bench/vk_probe).
  virtual gpu::Runtime* runtime() { return nullptr; }
  // Submission counters (Vulkan); the CPU backends count none.
  virtual gpu::RuntimeStats stats() const { return {}; }
  // Threads an async queue should use to feed this backend: several for a device (so that calls
  // are recorded while others run, and batched), one for the CPU paths (calls back to back).
  virtual unsigned asyncWorkers() const { return 1; }
};

std::unique_ptr<ExecBackend> makeCpuBackend();
std::unique_ptr<ExecBackend> makeCpuFastBackend(unsigned threads);
std::unique_ptr<ExecBackend> makeVulkanBackend(std::unique_ptr<gpu::Runtime> runtime);

}  // namespace vkrot::engine
