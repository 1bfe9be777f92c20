// Engine's rotation-maths operations of this group: arguments validated, then run as Dispatches
// through Engine::Impl (engine_impl.hpp), synchronously or on the async queue.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

[[noreturn]] void reject(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A keyframe-slerp call checked and prepared on the calling thread.
struct KeyframeCall {
  ref::KeyframeTable table;
  std::span<const float> times;
  std::span<glm::quat> out;
};

void checkKeyframes(const char* call, std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations) {
  if (keyTimes.size() != keyRotations.size()) {
    reject(std::string(call) + ": " + std::to_string(keyTimes.size()) + " keyframe times but " +
           std::to_string(keyRotations.size()) + " keyframe rotations");
  }
  if (keyTimes.size() < 2) reject(std::string(call) + ": at least 2 keyframes are needed, got " + std::to_string(keyTimes.size()));
  if (keyTimes.size() > (std::size_t(1) << 24)) reject(std::string(call) + ": more than 2^24 keyframes");
  for (std::size_t i = 0; i < keyTimes.size(); ++i) {
    if (!std::isfinite(keyTimes[i])) reject(std::string(call) + ": keyframe " + std::to_string(i) + "'s time is not finite");
    if (i > 0 && !(keyTimes[i] > keyTimes[i - 1])) {
      reject(std::string(call) + ": keyframe times must be strictly increasing, but keyframe " + std::to_string(i) +
             " (" + number(keyTimes[i]) + ") is not after keyframe " + std::to_string(i - 1) + " (" +
             number(keyTimes[i - 1]) + ")");
    }
    const glm::dquat& q = keyRotations[i];
    const bool finite = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
    if (!finite || (q.x == 0 && q.y == 0 && q.z == 0 && q.w == 0)) {
      reject(std::string(call) + ": keyframe " + std::to_string(i) + "'s rotation is zero or not finite");
    }
  }
}

std::shared_ptr<KeyframeCall> prepareKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                               std::span<const float> times, std::span<glm::quat> out,
                                               const KeyframeOptions& options) {
  constexpr const char* kCall = "slerpKeyframes";
  checkKeyframes(kCall, keyTimes, keyRotations);
  if (!std::isfinite(options.timeOrigin)) reject(std::string(kCall) + ": the time origin is not finite");
  if (times.size() != out.size()) {
    reject(std::string(kCall) + ": " + std::to_string(times.size()) + " query times but the output has " +
           std::to_string(out.size()) + " elements");
  }
  const auto* tb = reinterpret_cast<const std::byte*>(times.data());
  const auto* ob = reinterpret_cast<const std::byte*>(out.data());
  if (!times.empty() && tb < ob + out.size_bytes() && ob < tb + times.size_bytes()) {
    reject(std::string(kCall) + ": the query times and the output share memory");
  }
  auto c = std::make_shared<KeyframeCall>();
  c->table = ref::makeKeyframeTable(keyTimes, keyRotations, options.timeOrigin);
  const float* kt = c->table.data.data();
  const std::uint32_t k = c->table.keyCount;
  for (std::uint32_t i = 1; i < k; ++i) {
    if (!(kt[i] > kt[i - 1])) {
      reject(std::string(kCall) + ": keyframes " + std::to_string(i - 1) + " and " + std::to_string(i) +
             " fall on the same float time relative to the time origin " + number(options.timeOrigin) +
             " (choose an origin nearer the keyframes)");
    }
  }
  if (!std::isfinite(kt[0]) || !std::isfinite(kt[k - 1])) {
    reject(std::string(kCall) + ": the keyframe times relative to the time origin do not fit in float");
  }
  const float lo = kt[0], hi = kt[k - 1];
  const bool clamp = options.outside == OutOfRange::Clamp;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const float t = times[i];
    if (std::isnan(t)) reject(std::string(kCall) + ": query time " + std::to_string(i) + " is NaN");
    if (!clamp && (t < lo || t > hi)) {
      reject(std::string(kCall) + ": query time " + std::to_string(i) + " (" + number(options.timeOrigin + t) +
             ") is outside the keyframes' range [" + number(keyTimes.front()) + ", " + number(keyTimes.back()) +
             "] (OutOfRange::Clamp clamps it)");
    }
  }
  c->times = times;
  c->out = out;
  return c;
}

// Runs a prepared keyframe slerp. The CPU backends read the table through the in1 pointer. The
// Vulkan runtime binds every array per element, so there the table travels as the leading bytes
// of a per-element array of `stride` floats per element, in pieces of at most kPiece queries:
// small enough that the runtime never splits a piece further (its chunks are >= 64 Ki elements
// at the device limits Vulkan guarantees), so each piece's table starts at its element 0 (and a
// batched small call's at its own first element: KeyframeSlerpParams).
void runKeyframes(Engine::Impl& impl, const KeyframeCall& c) {
  const std::size_t n = c.times.size();
  if (n == 0) return;
  Dispatch d;
  d.kernel = KernelId::KeyframeSlerp;
  d.arrays[iface::kBindingOut] = {nullptr, c.out.data(), sizeof(glm::quat)};
  const std::size_t tableFloats = c.table.data.size();
  gpu::Runtime* runtime = impl.exec->runtime();
  if (runtime == nullptr) {
    d.count = n;
    d.arrays[iface::kBindingIn0] = {c.times.data(), nullptr, sizeof(float)};
    d.arrays[iface::kBindingIn1] = {c.table.data.data(), nullptr, sizeof(float)};
    gpu::setParams<KernelId::KeyframeSlerp>(d.push, {c.table.keyCount, 0u, 0u, 0u});
    impl.run(d);
    return;
  }
  constexpr std::size_t kPiece = std::size_t(1) << 16;
  auto strideFor = [&](std::size_t count) { return std::max<std::size_t>(1, (tableFloats + count - 1) / count); };
  std::size_t piece = std::min(n, kPiece);
  {
    Dispatch probe = d;
    probe.count = piece;
    probe.arrays[iface::kBindingIn0] = {c.times.data(), nullptr, sizeof(float)};
    probe.arrays[iface::kBindingIn1] = {c.table.data.data(), nullptr,
                                        static_cast<std::uint32_t>(4 * strideFor(piece))};
    piece = std::min(piece, runtime->chunkElements(probe));
  }
  const std::size_t last = n % piece == 0 ? piece : n % piece;
  std::vector<float> padded(std::max(piece * strideFor(piece), last * strideFor(last)), 0.0f);
  std::copy(c.table.data.begin(), c.table.data.end(), padded.begin());
  for (std::size_t first = 0; first < n; first += piece) {
    const std::size_t count = std::min(piece, n - first);
    const std::size_t stride = strideFor(count);
    Dispatch part = d;
    part.count = count;
    part.arrays[iface::kBindingOut].write = c.out.data() + first;
    part.arrays[iface::kBindingIn0] = {c.times.data() + first, nullptr, sizeof(float)};
    part.arrays[iface::kBindingIn1] = {padded.data(), nullptr, static_cast<std::uint32_t>(4 * stride)};
    gpu::setParams<KernelId::KeyframeSlerp>(part.push,
                                            {c.table.keyCount, static_cast<std::uint32_t>(stride), 0u, 0u});
    impl.run(part);
  }
}

}  // namespace

void Engine::slerpKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                            std::span<const float> times, std::span<glm::quat> out, const KeyframeOptions& options) {
  runKeyframes(*impl_, *prepareKeyframes(keyTimes, keyRotations, times, out, options));
}

Future Engine::slerpKeyframesAsync(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                   std::span<const float> times, std::span<glm::quat> out,
                                   const KeyframeOptions& options) {
  std::shared_ptr<KeyframeCall> call;
  try {
    call = prepareKeyframes(keyTimes, keyRotations, times, out, options);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([this, call] { runKeyframes(*impl_, *call); });
}

}  // namespace vkrot
