// Engine's rotation-maths operations of this group: arguments validated, then run as Dispatches
// through Engine::Impl (engine_impl.hpp), synchronously or on the async queue.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "engine/keyframe_calls.hpp"
#include "vkrot/reference_spline.hpp"
#include "vkrot/reference_trajectory.hpp"

namespace vkrot {
namespace {

using engine::reject;
using engine::runTableDispatch;
using gpu::Dispatch;
using gpu::KernelId;

// A keyframe-slerp call checked and prepared on the calling thread.
struct KeyframeCall {
  ref::KeyframeTable table;
  std::span<const float> times;
  std::span<glm::quat> out;
};

std::shared_ptr<KeyframeCall> prepareKeyframes(std::span<const double> keyTimes, std::span<const glm::dquat> keyRotations,
                                               std::span<const float> times, std::span<glm::quat> out,
                                               const KeyframeOptions& options, const char* kCall = "slerpKeyframes") {
  engine::checkKeyframes(kCall, keyTimes, keyRotations, options);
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
  c->table = ref::makeKeyframeTable(keyTimes, keyRotations, options.timeOrigin, options.outside == OutOfRange::Clamp);
  engine::checkTableAndQueries(kCall, c->table, keyTimes, times, options);
  c->times = times;
  c->out = out;
  return c;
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
  // The rotations, the times and the queries as slerpKeyframes (or rotationSpline) checks them.
  engine::checkKeyframes(kCall, keyTimes, rotations, options);
  auto c = std::make_shared<PoseCall>();
  const bool clamp = options.outside == OutOfRange::Clamp;
  const bool spline = options.rotation == KeyframeRotation::Spline;
  if (spline) {
    ref::RotationSplineSolution solved;
    const ref::RotationSplineSolution& solution = engine::splineFor(kCall, keyTimes, rotations, options, solved);
    c->table = ref::makeSplinePoseTable(keyTimes, solution, translations, options.timeOrigin, clamp);
    const std::size_t head = ref::KeyframeTable::timesFloats(c->table.keyCount);
    for (std::size_t i = head; i < c->table.data.size(); ++i) {
      if (!std::isfinite(c->table.data[i])) {
        reject(std::string(kCall) + ": the rotation spline's coefficients do not fit in float (rates too large)");
      }
    }
  } else {
    c->table = ref::makePoseTable(keyTimes, rotations, translations, options.timeOrigin, clamp);
  }
  engine::checkTableAndQueries(kCall, c->table, keyTimes, times, options);
  Dispatch& d = c->d;
  d.kernel = KernelId::DeskewKeyframes;
  d.pointStride = in.stride();
  d.count = in.size();
  d.push.head.flags = (rotateOnly ? iface::kFlagRotateOnly : 0u) | (spline ? iface::kFlagDeskewSpline : 0u);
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
