// The checks and the table dispatch of the keyframe calls (keyframe_calls.hpp).
#include "engine/keyframe_calls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace vkrot::engine {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const ref::RotationSplineSolution& splineFor(const char* call, std::span<const double> keyTimes,
                                             std::span<const glm::dquat> keyRotations, const KeyframeOptions& options,
                                             ref::RotationSplineSolution& storage) {
  const std::string c(call);
  const ref::RotationSplineSolution* s = options.solvedSpline;
  if (s == nullptr) {
    storage = ref::solveRotationSpline(keyTimes, keyRotations);
    s = &storage;
  } else {
    const std::size_t k = keyTimes.size();
    const bool sized = s->times.size() == k && s->rotations.size() == k && s->rates.size() == k &&
                       s->rotvecs.size() == k - 1 && s->rotvecDots.size() == k - 1;
    if (!sized || !std::equal(keyTimes.begin(), keyTimes.end(), s->times.begin())) {
      reject(c + ": options.solvedSpline was not solved for these keyframe times");
    }
    // The solve's own unit keyframes (ref::normalize, hemisphere-chained), compared exactly up
    // to sign (the same rotations; the outputs then take the solution's signs).
    const std::vector<glm::dquat> chained = ref::chainHemispheres(keyRotations);
    for (std::size_t i = 0; i < k; ++i) {
      if (!(s->rotations[i] == chained[i] || s->rotations[i] == -chained[i])) {
        reject(c + ": options.solvedSpline was not solved for these keyframe rotations (keyframe " +
               std::to_string(i) + " differs)");
      }
    }
  }
  if (!s->converged) {
    reject(c + ": the rotation spline's angular rates did not converge after " + std::to_string(s->iterations) +
           " sweeps of SciPy's fixed-point iteration (keyframes turning fast between very uneven gaps)");
  }
  return *s;
}

void checkKeyframes(const char* call, std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                    const KeyframeOptions& options) {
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
}

void checkTableAndQueries(const char* call, const ref::KeyframeTable& table, std::span<const double> keyTimes,
                          std::span<const float> times, const KeyframeOptions& options) {
  const std::string c(call);
  const float* kt = table.data.data();
  const std::uint32_t k = table.keyCount;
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
  const bool clamp = options.outside == OutOfRange::Clamp;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const float t = times[i];
    if (std::isnan(t)) reject(c + ": query time " + std::to_string(i) + " is NaN");
    const double at = options.timeOrigin + double(t);  // the check in double: exact enough
    if (!clamp && (at < keyTimes.front() || at > keyTimes.back())) {
      reject(c + ": query time " + std::to_string(i) + " (" + number(at) + ") is outside the keyframes' range [" +
             number(keyTimes.front()) + ", " + number(keyTimes.back()) + "] (OutOfRange::Clamp clamps it)");
    }
  }
}

void runTableDispatch(Engine::Impl& impl, gpu::Dispatch d, const ref::KeyframeTable& table,
                      std::uint32_t tableBinding) {
  using gpu::KernelId;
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
    gpu::Dispatch probe = d;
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
    gpu::Dispatch part = d;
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

}  // namespace vkrot::engine
