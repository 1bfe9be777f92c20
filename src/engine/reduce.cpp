// Engine's rotation-maths operations of this group: arguments validated, then run as Dispatches
// through Engine::Impl (engine_impl.hpp), synchronously or on the async queue.
//
// A reduction is one Dispatch whose elements are blocks of B records (elementBytes = B * record
// size), each writing one partial record (interface.h); the host adds the partials and the tail
// (count mod B records) in double, then solves in double (reference_reduce.hpp).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "vkrot/reference_reduce.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

using engine::reject;

// Records per block: small on the device and the reference (the Kahan sums in float stay short,
// the partials many enough to spread over the device), large on CpuFast (float sums of four
// terms, then double lanes: cpufast/reduce.hpp states the bound for blocks of up to 2^14).
std::size_t blockSizeFor(Backend backend) { return backend == Backend::CpuFast ? 16384 : 64; }

// The partial records: floats (interface.h) on the device and the reference; doubles on CpuFast,
// whose block sums are in double already (no rounding to float: cpufast/reduce.hpp).
class Partials {
 public:
  Partials(Backend backend, std::size_t n) : fast_(backend == Backend::CpuFast) {
    if (fast_) {
      d_.resize(n);
    } else {
      f_.resize(n);
    }
  }
  gpu::HostArray binding(std::size_t perRecord) {
    if (fast_) return {nullptr, d_.data(), static_cast<std::uint32_t>(perRecord * sizeof(double))};
    return {nullptr, f_.data(), static_cast<std::uint32_t>(perRecord * sizeof(float))};
  }
  double operator[](std::size_t i) const { return fast_ ? d_[i] : static_cast<double>(f_[i]); }

 private:
  bool fast_;
  std::vector<float> f_;
  std::vector<double> d_;
};

void checkWeights(const char* call, std::span<const float> w, std::size_t n) {
  if (!w.empty() && w.size() != n) {
    reject(std::string(call) + ": " + std::to_string(w.size()) + " weights for " + std::to_string(n) +
           " elements");
  }
}

struct MeanArgs {
  std::span<const float> q;  // xyzw, 4 per quaternion
  std::span<const float> w;
};

MeanArgs checkMean(std::span<const glm::quat> q, std::span<const float> w) {
  if (q.empty()) reject("meanRotation: no quaternions");
  checkWeights("meanRotation", w, q.size());
  return {{&q.data()->x, q.size() * 4}, w};
}

MeanRotation runMean(Engine::Impl& impl, const MeanArgs& args) {
  const std::size_t n = args.q.size() / 4;
  const std::size_t block = blockSizeFor(impl.backend);
  const std::size_t blocks = n / block;
  const float* w = args.w.empty() ? nullptr : args.w.data();
  std::array<double, ref::kMeanSums> sums{};
  if (blocks > 0) {
    Partials partials(impl.backend, blocks * ref::kMeanSums);
    Dispatch d;
    d.kernel = KernelId::ReduceMean;
    d.count = blocks;
    d.push.head.flags = w ? iface::kFlagReduceWeighted : 0u;
    gpu::setParams<KernelId::ReduceMean>(d.push, {static_cast<std::uint32_t>(block), 0u, 0u, 0u});
    const auto bytes = static_cast<std::uint32_t>(block * 4 * sizeof(float));
    d.arrays[iface::kBindingOut] = partials.binding(ref::kMeanSums);
    d.arrays[iface::kBindingIn0] = {args.q.data(), nullptr, bytes};
    // Unweighted: the binding is unused; the quaternions' own range stands in.
    d.arrays[iface::kBindingIn1] = {w ? w : args.q.data(), nullptr, static_cast<std::uint32_t>(block * sizeof(float))};
    impl.run(d);
    for (std::size_t i = 0; i < blocks; ++i) {
      for (std::size_t j = 0; j < ref::kMeanSums; ++j) sums[j] += partials[i * ref::kMeanSums + j];
    }
  }
  const std::size_t done = blocks * block;
  ref::meanSumsDouble(args.q.data() + 4 * done, w ? w + done : nullptr, n - done, sums.data());
  if (sums[11] > 0.0) {  // name the first record left out
    for (std::size_t i = 0; i < n; ++i) {
      std::array<double, ref::kMeanSums> one{};
      ref::meanSumsDouble(args.q.data() + 4 * i, w ? w + i : nullptr, 1, one.data());
      if (one[11] == 0.0) continue;
      const bool badWeight = w && !(w[i] >= 0.0f && w[i] <= std::numeric_limits<float>::max());
      reject("meanRotation: " + std::string(badWeight ? "weight " : "quaternion ") + std::to_string(i) +
             (badWeight ? " is negative or not finite" : " is zero or not finite"));
    }
  }
  if (!(sums[10] > 0.0)) reject("meanRotation: the weights sum to 0");
  return ref::meanFromSums(sums);
}

struct PairArgs {
  const char* call;
  ConstPointSpan a, b;
  std::span<const float> w;
};

void checkPairs(const PairArgs& p) {
  if (p.a.size() == 0) reject(std::string(p.call) + ": no points");
  if (p.a.size() != p.b.size()) {
    reject(std::string(p.call) + ": " + std::to_string(p.a.size()) + " points against " +
           std::to_string(p.b.size()));
  }
  if (p.a.stride() != p.b.stride()) reject(std::string(p.call) + ": the two point arrays have different layouts");
  checkWeights(p.call, p.w, p.a.size());
}

// The summed pair record with a and b shifted by the given offsets (floats).
std::array<double, ref::kPairSums> runPairs(Engine::Impl& impl, const PairArgs& p, const float* offA,
                                            const float* offB) {
  const std::size_t n = p.a.size();
  const std::uint32_t stride = p.a.stride();
  const std::size_t block = blockSizeFor(impl.backend);
  const std::size_t blocks = n / block;
  const float* w = p.w.empty() ? nullptr : p.w.data();
  std::array<double, ref::kPairSums> sums{};
  if (blocks > 0) {
    Partials partials(impl.backend, blocks * ref::kPairSums);
    Dispatch d;
    d.kernel = KernelId::ReducePairs;
    d.pointStride = stride;
    d.count = blocks;
    d.push.head.flags = w ? iface::kFlagReduceWeighted : 0u;
    gpu::setParams<KernelId::ReducePairs>(
        d.push, {{offA[0], offA[1], offA[2]}, static_cast<std::uint32_t>(block), {offB[0], offB[1], offB[2]}, 0.0f});
    const auto bytes = static_cast<std::uint32_t>(block * stride * sizeof(float));
    d.arrays[iface::kBindingOut] = partials.binding(ref::kPairSums);
    d.arrays[iface::kBindingIn0] = {p.a.data(), nullptr, bytes};
    d.arrays[iface::kBindingIn1] = {p.b.data(), nullptr, bytes};
    d.arrays[iface::kBindingIn2] = {w ? w : p.a.data(), nullptr, static_cast<std::uint32_t>(block * sizeof(float))};
    impl.run(d);
    for (std::size_t i = 0; i < blocks; ++i) {
      for (std::size_t j = 0; j < ref::kPairSums; ++j) sums[j] += partials[i * ref::kPairSums + j];
    }
  }
  const std::size_t done = blocks * block;
  ref::pairsSumsDouble(p.a.data() + stride * done, p.b.data() + stride * done, stride, w ? w + done : nullptr,
                       n - done, offA, offB, sums.data());
  if (sums[18] > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      std::array<double, ref::kPairSums> one{};
      ref::pairsSumsDouble(p.a.data() + stride * i, p.b.data() + stride * i, stride, w ? w + i : nullptr, 1,
                           offA, offB, one.data());
      if (one[18] == 0.0) continue;
      const bool badWeight = w && !(w[i] >= 0.0f && w[i] <= std::numeric_limits<float>::max());
      reject(std::string(p.call) + ": " + (badWeight ? "weight " : "pair ") + std::to_string(i) +
             (badWeight ? " is negative or not finite" : " is not finite (or its squares overflow)"));
    }
  }
  if (!(sums[0] > 0.0)) reject(std::string(p.call) + ": the weights sum to 0");
  return sums;
}

VectorAlignment runAlignVectors(Engine::Impl& impl, const PairArgs& p) {
  const float zero[3] = {0.0f, 0.0f, 0.0f};
  return ref::kabschFromSums(runPairs(impl, p, zero, zero), p.a.size());
}

// Umeyama: a = dst, b = src, each shifted by its first point (exact floats) so that the centred
// sums lose nothing to cancellation far from the origin.
RigidAlignment runUmeyama(Engine::Impl& impl, const PairArgs& p, bool withScaling) {
  const float* offA = p.a.data();
  const float* offB = p.b.data();
  const double oa[3] = {offA[0], offA[1], offA[2]};
  const double ob[3] = {offB[0], offB[1], offB[2]};
  const float fa[3] = {offA[0], offA[1], offA[2]};
  const float fb[3] = {offB[0], offB[1], offB[2]};
  if (!(std::isfinite(fa[0]) && std::isfinite(fa[1]) && std::isfinite(fa[2]) && std::isfinite(fb[0]) &&
        std::isfinite(fb[1]) && std::isfinite(fb[2]))) {
    reject(std::string(p.call) + ": pair 0 is not finite");
  }
  return ref::umeyamaFromSums(runPairs(impl, p, fa, fb), oa, ob, withScaling);
}

}  // namespace

MeanRotation Engine::meanRotation(std::span<const glm::quat> q, std::span<const float> weights) {
  return runMean(*impl_, checkMean(q, weights));
}

Future Engine::meanRotationAsync(std::span<const glm::quat> q, std::span<const float> weights,
                                 MeanRotation& result) {
  MeanArgs args;
  try {
    args = checkMean(q, weights);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([impl = impl_.get(), args, &result] { result = runMean(*impl, args); });
}

VectorAlignment Engine::alignVectors(ConstPointSpan a, ConstPointSpan b, std::span<const float> weights) {
  const PairArgs p{"alignVectors", a, b, weights};
  checkPairs(p);
  return runAlignVectors(*impl_, p);
}

Future Engine::alignVectorsAsync(ConstPointSpan a, ConstPointSpan b, std::span<const float> weights,
                                 VectorAlignment& result) {
  const PairArgs p{"alignVectors", a, b, weights};
  try {
    checkPairs(p);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([impl = impl_.get(), p, &result] { result = runAlignVectors(*impl, p); });
}

RigidAlignment Engine::umeyama(ConstPointSpan src, ConstPointSpan dst, bool withScaling) {
  const PairArgs p{"umeyama", dst, src, {}};
  checkPairs(p);
  return runUmeyama(*impl_, p, withScaling);
}

Future Engine::umeyamaAsync(ConstPointSpan src, ConstPointSpan dst, bool withScaling, RigidAlignment& result) {
  const PairArgs p{"umeyama", dst, src, {}};
  try {
    checkPairs(p);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork(
      [impl = impl_.get(), p, withScaling, &result] { result = runUmeyama(*impl, p, withScaling); });
}

}  // namespace vkrot
