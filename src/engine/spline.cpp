// Engine's smooth interpolation (vkrot/spline.hpp): the rotation spline and squad, checked and
// prepared on the calling thread (the spline's solve in double), then run as Dispatches through
// Engine::Impl, synchronously or on the async queue.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "vkrot/reference_spline.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

[[noreturn]] void reject(const std::string& message) { throw Error(Error::Kind::InvalidArgument, message); }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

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

// The checks of slerpKeyframes (the same messages), then the table.
std::shared_ptr<SplineCall> prepare(const char* call, std::span<const double> keyTimes,
                                    std::span<const glm::dquat> keyRotations, std::span<const float> times,
                                    const KeyframeOptions& options, bool squad) {
  const std::string c(call);
  if (keyTimes.size() != keyRotations.size()) {
    reject(c + ": " + std::to_string(keyTimes.size()) + " keyframe times but " + std::to_string(keyRotations.size()) +
           " keyframe rotations");
  }
  if (keyTimes.size() < 2) reject(c + ": at least 2 keyframes are needed, got " + std::to_string(keyTimes.size()));
  if (keyTimes.size() > (std::size_t(1) << 24)) reject(c + ": more than 2^24 keyframes");
  for (std::size_t i = 0; i < keyTimes.size(); ++i) {
    if (!std::isfinite(keyTimes[i])) reject(c + ": keyframe " + std::to_string(i) + "'s time is not finite");
    if (i > 0 && !(keyTimes[i] > keyTimes[i - 1])) {
      reject(c + ": keyframe times must be strictly increasing, but keyframe " + std::to_string(i) + " (" +
             number(keyTimes[i]) + ") is not after keyframe " + std::to_string(i - 1) + " (" +
             number(keyTimes[i - 1]) + ")");
    }
    const glm::dquat& q = keyRotations[i];
    const bool finite = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
    if (!finite || (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0)) {
      reject(c + ": keyframe " + std::to_string(i) + "'s rotation is zero or not finite");
    }
  }
  if (!std::isfinite(options.timeOrigin)) reject(c + ": the time origin is not finite");
  auto p = std::make_shared<SplineCall>();
  const bool clamp = options.outside == OutOfRange::Clamp;
  if (squad) {
    p->table = ref::makeSquadTable(keyTimes, keyRotations, options.timeOrigin, clamp);
  } else {
    const ref::RotationSplineSolution solution = ref::solveRotationSpline(keyTimes, keyRotations);
    if (!solution.converged) {
      reject(c + ": the spline's angular rates did not converge after " + std::to_string(solution.iterations) +
             " sweeps of SciPy's fixed-point iteration (keyframes turning fast between very uneven gaps)");
    }
    p->table = ref::makeSplineTable(keyTimes, solution, options.timeOrigin, clamp);
  }
  const float* kt = p->table.data.data();
  const std::uint32_t k = p->table.keyCount;
  for (std::uint32_t i = 1; i < k; ++i) {
    if (!(kt[i] > kt[i - 1])) {
      reject(c + ": keyframes " + std::to_string(i - 1) + " and " + std::to_string(i) +
             " fall on the same float time relative to the time origin " + number(options.timeOrigin) +
             " (choose an origin nearer the keyframes)");
    }
  }
  if (!std::isfinite(kt[0]) || !std::isfinite(kt[k - 1])) {
    reject(c + ": the keyframe times relative to the time origin do not fit in float");
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const float t = times[i];
    if (std::isnan(t)) reject(c + ": query time " + std::to_string(i) + " is NaN");
    const double at = options.timeOrigin + double(t);
    if (!clamp && (at < keyTimes.front() || at > keyTimes.back())) {
      reject(c + ": query time " + std::to_string(i) + " (" + number(at) + ") is outside the keyframes' range [" +
             number(keyTimes.front()) + ", " + number(keyTimes.back()) + "] (OutOfRange::Clamp clamps it)");
    }
  }
  for (std::size_t i = ref::KeyframeTable::timesFloats(k); i < p->table.data.size(); ++i) {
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

// Runs a Dispatch whose binding `tableBinding` is a keyframe table: as trajectory.cpp's
// runTableDispatch (the CPU backends read the table through its pointer; on Vulkan the table
// travels as the leading bytes of a per-element array of `stride` floats per element, in pieces
// of at most kPiece elements, so that each piece's table starts at its element 0).
void runTableDispatch(Engine::Impl& impl, Dispatch d, const ref::KeyframeTable& table, std::uint32_t tableBinding) {
  const std::size_t n = d.count;
  if (n == 0) return;
  const std::size_t tableFloats = table.data.size();
  gpu::Runtime* runtime = impl.exec->runtime();
  if (runtime == nullptr) {
    d.arrays[tableBinding] = {table.data.data(), nullptr, sizeof(float)};
    gpu::setParams<KernelId::KeyframeSlerp>(d.push, {table.keyCount, 0u, 0u, 0u});
    impl.run(d);
    return;
  }
  constexpr std::size_t kPiece = std::size_t(1) << 16;
  auto strideFor = [&](std::size_t count) { return std::max<std::size_t>(1, (tableFloats + count - 1) / count); };
  std::size_t piece = std::min(n, kPiece);
  {
    Dispatch probe = d;
    probe.count = piece;
    probe.arrays[tableBinding] = {table.data.data(), nullptr, static_cast<std::uint32_t>(4 * strideFor(piece))};
    piece = std::min(piece, runtime->chunkElements(probe));
  }
  const std::size_t last = n % piece == 0 ? piece : n % piece;
  std::vector<float> padded(std::max(piece * strideFor(piece), last * strideFor(last)), 0.0f);
  std::copy(table.data.begin(), table.data.end(), padded.begin());
  const std::uint32_t bindings = gpu::kernelSpec(d.kernel).bindings;
  for (std::size_t first = 0; first < n; first += piece) {
    const std::size_t count = std::min(piece, n - first);
    const std::size_t stride = strideFor(count);
    Dispatch part = d;
    part.count = count;
    for (std::uint32_t b = 0; b < bindings; ++b) {
      if (b == tableBinding) continue;
      const std::size_t offset = first * d.arrays[b].elementBytes;
      if (d.arrays[b].read) part.arrays[b].read = static_cast<const std::byte*>(d.arrays[b].read) + offset;
      if (d.arrays[b].write) part.arrays[b].write = static_cast<std::byte*>(d.arrays[b].write) + offset;
    }
    part.arrays[tableBinding] = {padded.data(), nullptr, static_cast<std::uint32_t>(4 * stride)};
    gpu::setParams<KernelId::KeyframeSlerp>(part.push, {table.keyCount, static_cast<std::uint32_t>(stride), 0u, 0u});
    impl.run(part);
  }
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
