#include "cpufast/bandwidth.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <memory>

#include "cpufast/cpufast.hpp"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpufast/bandwidth.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace vkrot::cpufast::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void ScaleRange(float* data, float factor, std::size_t begin, std::size_t end) {
  const hn::ScalableTag<float> d;
  const std::size_t n = hn::Lanes(d);
  const auto f = hn::Set(d, factor);
  std::size_t i = begin;
  for (; i + 4 * n <= end; i += 4 * n) {  // four independent vectors keep the loads in flight
    const auto a = hn::LoadU(d, data + i), b = hn::LoadU(d, data + i + n);
    const auto c = hn::LoadU(d, data + i + 2 * n), e = hn::LoadU(d, data + i + 3 * n);
    hn::StoreU(a * f, d, data + i);
    hn::StoreU(b * f, d, data + i + n);
    hn::StoreU(c * f, d, data + i + 2 * n);
    hn::StoreU(e * f, d, data + i + 3 * n);
  }
  for (; i < end; ++i) data[i] *= factor;
}

std::int64_t StreamDispatchedTarget() { return HWY_TARGET; }

}  // namespace vkrot::cpufast::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vkrot::cpufast {

HWY_EXPORT(ScaleRange);
HWY_EXPORT(StreamDispatchedTarget);

std::int64_t detail::streamTarget() { return HWY_DYNAMIC_DISPATCH(StreamDispatchedTarget)(); }

void streamInPlace(ThreadPool& pool, float* data, std::size_t n, float factor) {
  forRange(pool, n, [&](std::size_t b, std::size_t e) {
    HWY_DYNAMIC_DISPATCH(ScaleRange)(data, factor, b, e);
  });
}

Bandwidth measureInPlaceBandwidth(ThreadPool& pool, std::size_t bytes, int repeats) {
  const std::size_t n = bytes / sizeof(float);
  std::unique_ptr<float[]> buffer(new float[n]);
  std::fill_n(buffer.get(), n, 1.0f);
  streamInPlace(pool, buffer.get(), n);  // warm up: page faults, thread wake-up
  Bandwidth best{0.0, 0.0};
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const auto start = std::chrono::steady_clock::now();
    streamInPlace(pool, buffer.get(), n);
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (best.seconds == 0.0 || s < best.seconds) best = {2.0 * double(n * sizeof(float)) / s, s};
  }
  return best;
}

}  // namespace vkrot::cpufast
#endif  // HWY_ONCE
