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
                                               const KeyframeOptions& options, const char* kCall = "slerpKeyframes") {
  checkKeyframes(kCall, keyTimes, keyRotations);
  if (!std::isfinite(options.timeOrigin)) reject(std::string(kCall) + ": the time origin is not finite");
  if (times.size() != out.size()) {
    reject(std::string(kCall) + ": " + std::to_string(times.size()) + " query times but the output has " +
           std::to_string(out.size()) + " elements");
  }
  const auto* tb = reinterpret_cast<const std::byte*>(times.data());
  const auto* ob = reinterpret_cast<const std::byte*>(out.data());
  if (!times.empty() && ob != nullptr && tb < ob + out.size_bytes() && ob < tb + times.size_bytes()) {
    reject(std::string(kCall) + ": the query times and the output share memory");
  }
  auto c = std::make_shared<KeyframeCall>();
  const bool clamp = options.outside == OutOfRange::Clamp;
  c->table = ref::makeKeyframeTable(keyTimes, keyRotations, options.timeOrigin, clamp);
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
  for (std::size_t i = 0; i < times.size(); ++i) {
    const float t = times[i];
    if (std::isnan(t)) reject(std::string(kCall) + ": query time " + std::to_string(i) + " is NaN");
    const double at = options.timeOrigin + double(t);  // the check in double: exact enough
    if (!clamp && (at < keyTimes.front() || at > keyTimes.back())) {
      reject(std::string(kCall) + ": query time " + std::to_string(i) + " (" + number(options.timeOrigin + t) +
             ") is outside the keyframes' range [" + number(keyTimes.front()) + ", " + number(keyTimes.back()) +
             "] (OutOfRange::Clamp clamps it)");
    }
  }
  c->times = times;
  c->out = out;
  return c;
}

// Runs a Dispatch whose binding `tableBinding` is a keyframe table (the other inputs and the
// output per element). The CPU backends read the table through its pointer. The Vulkan runtime
// binds every array per element, so there the table travels as the leading bytes of a
// per-element array of `stride` floats per element, in pieces of at most kPiece elements: small
// enough that the runtime never splits a piece further (its chunks are >= 64 Ki elements at the
// limits Vulkan guarantees; chunkElements is asked too), so each piece's table starts at its
// element 0 (and a batched small call's at its own first element: KeyframeSlerpParams).
void runTableDispatch(Engine::Impl& impl, gpu::Dispatch d, const ref::KeyframeTable& table,
                      std::uint32_t tableBinding) {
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

void runKeyframes(Engine::Impl& impl, const KeyframeCall& c) {
  Dispatch d;
  d.kernel = KernelId::KeyframeSlerp;
  d.count = c.times.size();
  d.arrays[iface::kBindingOut] = {nullptr, c.out.data(), sizeof(glm::quat)};
  d.arrays[iface::kBindingIn0] = {c.times.data(), nullptr, sizeof(float)};
  runTableDispatch(impl, d, c.table, iface::kBindingIn1);
}

// A de-skew along K poses, checked and prepared on the calling thread.
struct PoseCall {
  ref::KeyframeTable table;
  Dispatch d;
};

std::shared_ptr<PoseCall> preparePoses(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                       std::span<const float> times, ConstPointSpan in, PointSpan out,
                                       const KeyframeOptions& options, bool rotateOnly) {
  constexpr const char* kCall = "transformInterpolated";
  std::vector<glm::dquat> rotations;
  std::vector<glm::dvec3> translations;
  for (const Pose& p : keyPoses) {
    rotations.push_back(p.rotation);
    translations.push_back(p.translation);
  }
  if (in.stride() != out.stride()) reject(std::string(kCall) + ": input and output points have different layouts");
  if (in.size() != out.size()) {
    reject(std::string(kCall) + ": the input has " + std::to_string(in.size()) + " points but the output has " +
           std::to_string(out.size()));
  }
  if (times.size() != in.size()) {
    reject(std::string(kCall) + ": " + std::to_string(times.size()) + " times for " + std::to_string(in.size()) +
           " points");
  }
  const std::size_t pointBytes = in.stride() * sizeof(float);
  const auto* ib = reinterpret_cast<const std::byte*>(in.data());
  const auto* ob = reinterpret_cast<const std::byte*>(out.data());
  const auto* tb = reinterpret_cast<const std::byte*>(times.data());
  const std::size_t bytes = in.size() * pointBytes;
  if (bytes != 0 && ib != ob && ib < ob + bytes && ob < ib + bytes) {
    reject(std::string(kCall) + ": the input and the output overlap partially; pass the same array for in-place work, or disjoint arrays");
  }
  if (bytes != 0 && tb < ob + bytes && ob < tb + times.size_bytes()) {
    reject(std::string(kCall) + ": the times and the output share memory");
  }
  for (std::size_t i = 0; i < translations.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(static_cast<float>(translations[i][k]))) {
        reject(std::string(kCall) + ": keyframe " + std::to_string(i) + "'s translation is not finite in float");
      }
    }
  }
  // The rotations, the times and the queries as slerpKeyframes checks them (its output unused).
  std::vector<glm::quat> none;
  (void)prepareKeyframes(keyTimes, rotations, times, std::span<glm::quat>(none.data(), times.size()), options, kCall);
  auto c = std::make_shared<PoseCall>();
  c->table = ref::makePoseTable(keyTimes, rotations, translations, options.timeOrigin,
                                options.outside == OutOfRange::Clamp);
  Dispatch& d = c->d;
  d.kernel = KernelId::DeskewKeyframes;
  d.pointStride = in.stride();
  d.count = in.size();
  d.push.head.flags = rotateOnly ? iface::kFlagRotateOnly : 0u;
  d.arrays[iface::kBindingOut] = {nullptr, out.data(), static_cast<std::uint32_t>(pointBytes)};
  d.arrays[iface::kBindingIn0] = {in.data(), nullptr, static_cast<std::uint32_t>(pointBytes)};
  d.arrays[iface::kBindingIn1] = {times.data(), nullptr, sizeof(float)};
  return c;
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

namespace vkrot {

void Engine::transformInterpolated(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                   std::span<const float> times, PointSpan points, const KeyframeOptions& options,
                                   bool rotateOnly) {
  transformInterpolated(keyTimes, keyPoses, times, ConstPointSpan(points), points, options, rotateOnly);
}

void Engine::transformInterpolated(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                   std::span<const float> times, ConstPointSpan in, PointSpan out,
                                   const KeyframeOptions& options, bool rotateOnly) {
  const auto c = preparePoses(keyTimes, keyPoses, times, in, out, options, rotateOnly);
  runTableDispatch(*impl_, c->d, c->table, iface::kBindingIn2);
}

Future Engine::transformInterpolatedAsync(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                          std::span<const float> times, PointSpan points,
                                          const KeyframeOptions& options, bool rotateOnly) {
  return transformInterpolatedAsync(keyTimes, keyPoses, times, ConstPointSpan(points), points, options, rotateOnly);
}

Future Engine::transformInterpolatedAsync(std::span<const double> keyTimes, std::span<const Pose> keyPoses,
                                          std::span<const float> times, ConstPointSpan in, PointSpan out,
                                          const KeyframeOptions& options, bool rotateOnly) {
  std::shared_ptr<PoseCall> call;
  try {
    call = preparePoses(keyTimes, keyPoses, times, in, out, options, rotateOnly);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([this, call] { runTableDispatch(*impl_, call->d, call->table, iface::kBindingIn2); });
}

}  // namespace vkrot
