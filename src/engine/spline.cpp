// Engine's smooth interpolation (vkrot/spline.hpp): the rotation spline and squad, checked and
// prepared on the calling thread (the spline's solve in double), then run as Dispatches through
// Engine::Impl, synchronously or on the async queue.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "engine/keyframe_calls.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot {
namespace {

using engine::reject;
using engine::runTableDispatch;
using gpu::Dispatch;
using gpu::KernelId;

bool overlap(const void* a, std::size_t aBytes, const void* b, std::size_t bBytes) {
  const auto* x = static_cast<const std::byte*>(a);
  const auto* y = static_cast<const std::byte*>(b);
  return aBytes != 0 && bBytes != 0 && x < y + bBytes && y < x + aBytes;
}

// One output pass: the kernel, its flags and where it writes.
struct Pass {
  KernelId kernel;
  std::uint32_t flags;
  void* out;
  std::uint32_t elementBytes;
};

// A spline or squad call checked and prepared on the calling thread.
struct SplineCall {
  ref::KeyframeTable table;
  std::span<const float> times;
  std::vector<Pass> passes;
};

// The checks of slerpKeyframes (keyframe_calls.hpp: the same messages), then the table.
std::shared_ptr<SplineCall> prepare(const char* call, std::span<const double> keyTimes,
                                    std::span<const glm::dquat> keyRotations, std::span<const float> times,
                                    const KeyframeOptions& options, bool squad) {
  const std::string c(call);
  engine::checkKeyframes(call, keyTimes, keyRotations, options);
  auto p = std::make_shared<SplineCall>();
  const bool clamp = options.outside == OutOfRange::Clamp;
  if (squad) {
    p->table = ref::makeSquadTable(keyTimes, keyRotations, options.timeOrigin, clamp);
  } else {
    ref::RotationSplineSolution solved;
    const ref::RotationSplineSolution& solution = engine::splineFor(call, keyTimes, keyRotations, options, solved);
    p->table = ref::makeSplineTable(keyTimes, solution, options.timeOrigin, clamp);
  }
  engine::checkTableAndQueries(call, p->table, keyTimes, times, options);
  for (std::size_t i = ref::KeyframeTable::timesFloats(p->table.keyCount); i < p->table.data.size(); ++i) {
    if (!std::isfinite(p->table.data[i])) reject(c + ": the spline's coefficients do not fit in float (rates too large)");
  }
  p->times = times;
  return p;
}

// Adds an output pass after checking its size and that it shares no memory with the times or
// the passes before.
void addPass(const char* call, SplineCall& p, const char* what, KernelId kernel, std::uint32_t flags, void* out,
             std::size_t count, std::uint32_t elementBytes) {
  if (count != p.times.size()) {
    reject(std::string(call) + ": " + std::to_string(p.times.size()) + " query times but the " + what + " output has " +
           std::to_string(count) + " elements");
  }
  const std::size_t bytes = count * elementBytes;
  if (overlap(p.times.data(), p.times.size_bytes(), out, bytes)) {
    reject(std::string(call) + ": the query times and the " + what + " output share memory");
  }
  for (const Pass& q : p.passes) {
    if (overlap(q.out, count * q.elementBytes, out, bytes)) {
      reject(std::string(call) + ": the " + what + " output shares memory with another output");
    }
  }
  p.passes.push_back({kernel, flags, out, elementBytes});
}

std::shared_ptr<SplineCall> prepareSpline(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                          std::span<const float> times, const SplineOutputs& out,
                                          const KeyframeOptions& options) {
  constexpr const char* kCall = "rotationSpline";
  auto p = prepare(kCall, keyTimes, keyRotations, times, options, false);
  if (!out.rotations.empty()) {
    addPass(kCall, *p, "rotations", KernelId::RotationSpline, 0u, out.rotations.data(), out.rotations.size(),
            sizeof(glm::quat));
  }
  if (!out.angularVelocity.empty()) {
    addPass(kCall, *p, "angular velocity", KernelId::RotationSpline, iface::kFlagSplineVelocity,
            out.angularVelocity.data(), out.angularVelocity.size(), sizeof(glm::vec3));
  }
  if (!out.angularAcceleration.empty()) {
    addPass(kCall, *p, "angular acceleration", KernelId::RotationSpline, iface::kFlagSplineAcceleration,
            out.angularAcceleration.data(), out.angularAcceleration.size(), sizeof(glm::vec3));
  }
  return p;
}

std::shared_ptr<SplineCall> prepareSquad(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                         std::span<const float> times, std::span<glm::quat> out,
                                         const KeyframeOptions& options) {
  constexpr const char* kCall = "squadKeyframes";
  auto p = prepare(kCall, keyTimes, keyRotations, times, options, true);
  addPass(kCall, *p, "rotation", KernelId::SquadKeyframes, 0u, out.data(), out.size(), sizeof(glm::quat));
  return p;
}

void runSpline(Engine::Impl& impl, const SplineCall& c) {
  for (const Pass& pass : c.passes) {
    Dispatch d;
    d.kernel = pass.kernel;
    d.count = c.times.size();
    d.push.head.flags = pass.flags;
    d.arrays[iface::kBindingOut] = {nullptr, pass.out, pass.elementBytes};
    d.arrays[iface::kBindingIn0] = {c.times.data(), nullptr, sizeof(float)};
    runTableDispatch(impl, d, c.table, iface::kBindingIn1);
  }
}

}  // namespace

void Engine::rotationSpline(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                            std::span<const float> times, const SplineOutputs& out, const KeyframeOptions& options) {
  runSpline(*impl_, *prepareSpline(keyTimes, keyRotations, times, out, options));
}

Future Engine::rotationSplineAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                   std::span<const float> times, const SplineOutputs& out,
                                   const KeyframeOptions& options) {
  std::shared_ptr<SplineCall> call;
  try {
    call = prepareSpline(keyTimes, keyRotations, times, out, options);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([this, call] { runSpline(*impl_, *call); });
}

void Engine::squadKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                            std::span<const float> times, std::span<glm::quat> out, const KeyframeOptions& options) {
  runSpline(*impl_, *prepareSquad(keyTimes, keyRotations, times, out, options));
}

Future Engine::squadKeyframesAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                   std::span<const float> times, std::span<glm::quat> out,
                                   const KeyframeOptions& options) {
  std::shared_ptr<SplineCall> call;
  try {
    call = prepareSquad(keyTimes, keyRotations, times, out, options);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([this, call] { runSpline(*impl_, *call); });
}

}  // namespace vkrot
