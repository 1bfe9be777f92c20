// Engine's rotation-maths operations of this group: arguments validated, then run as Dispatches
// through Engine::Impl (engine_impl.hpp), synchronously or on the async queue.
#include <cstddef>
#include <string>
#include <vector>

#include "engine/engine_impl.hpp"
#include "vkrot/convert.hpp"
#include "vkrot/error.hpp"

namespace vkrot {
namespace {

using gpu::Dispatch;
using gpu::KernelId;

using engine::reject;

// Two arrays are the very same memory or disjoint (sameAllowed), or disjoint only.
void requireApart(const char* call, const char* a, const void* pa, std::size_t bytesA, const char* b,
                  const void* pb, std::size_t bytesB, bool sameAllowed) {
  if (bytesA == 0 || bytesB == 0) return;
  if (pa == pb && sameAllowed && bytesA == bytesB) return;
  const auto* x = static_cast<const std::byte*>(pa);
  const auto* y = static_cast<const std::byte*>(pb);
  if (x < y + bytesB && y < x + bytesA) {
    reject(std::string(call) + ": " + a + " and " + b +
           (sameAllowed ? " overlap; pass the same array for in-place work, or disjoint arrays"
                        : " overlap; they must be disjoint"));
  }
}

void requireSize(const char* call, const char* what, std::size_t got, std::size_t want) {
  if (got != want) {
    reject(std::string(call) + ": " + what + " has " + std::to_string(got) + " elements, expected " +
           std::to_string(want));
  }
}

std::uint32_t packedAxes(const ref::EulerSequence& s) {
  for (int a : s.axes) {
    if (a < 0 || a > 2) reject("convert: an Euler sequence axis is not 0, 1 or 2");
  }
  if (s.axes[0] == s.axes[1] || s.axes[1] == s.axes[2]) {
    reject("convert: the Euler sequence repeats an axis in consecutive places");
  }
  return std::uint32_t(s.axes[0]) | std::uint32_t(s.axes[1]) << 4 | std::uint32_t(s.axes[2]) << 8 |
         (s.intrinsic ? 4096u : 0u);
}

iface::ConvertParams convertParams(const RotationLayout& from, const RotationLayout& to) {
  const auto check = [](RotationFormat f) {
    if (static_cast<std::uint32_t>(f) > static_cast<std::uint32_t>(RotationFormat::Euler)) {
      reject("convert: unknown rotation format " + std::to_string(static_cast<std::uint32_t>(f)));
    }
  };
  check(from.format);
  check(to.format);
  const ref::EulerSequence& seq = from.format == RotationFormat::Euler ? from.sequence : to.sequence;
  if (from.format == RotationFormat::Euler && to.format == RotationFormat::Euler &&
      (from.sequence.axes != to.sequence.axes || from.sequence.intrinsic != to.sequence.intrinsic)) {
    reject("convert: Euler to Euler in another sequence goes through a quaternion array (two calls)");
  }
  iface::ConvertParams p{};
  p.from = static_cast<std::uint32_t>(from.format);
  p.to = static_cast<std::uint32_t>(to.format);
  p.axes = packedAxes(seq);
  const auto angled = [](const RotationLayout& l) {
    return l.degrees && (l.format == RotationFormat::Euler || l.format == RotationFormat::AxisAngle);
  };
  p.options = (angled(from) ? iface::kConvDegreesIn : 0u) | (angled(to) ? iface::kConvDegreesOut : 0u);
  return p;
}

Dispatch convertDispatch(const iface::ConvertParams& p, const float* in, std::size_t inFloats, void* out,
                         std::size_t outBytes, std::size_t n) {
  Dispatch d;
  d.kernel = KernelId::ConvertRotation;
  d.count = n;
  gpu::setParams<KernelId::ConvertRotation>(d.push, p);
  d.arrays[iface::kBindingOut] = {nullptr, out, static_cast<std::uint32_t>(outBytes)};
  d.arrays[iface::kBindingIn0] = {in, nullptr, static_cast<std::uint32_t>(inFloats * sizeof(float))};
  return d;
}

// The Dispatches of one convert call: the gimbal flags first (they read the input, which the
// conversion may overwrite in place), then the conversion.
std::vector<Dispatch> convertOps(const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
                                 std::span<float> out, std::span<std::uint32_t> gimbalLock) {
  constexpr const char* kCall = "convert";
  const std::size_t fi = floatsPerRotation(from.format), fo = floatsPerRotation(to.format);
  const iface::ConvertParams p = convertParams(from, to);
  if (in.size() % fi != 0) {
    reject(std::string(kCall) + ": the input has " + std::to_string(in.size()) + " floats, not a multiple of " +
           std::to_string(fi) + " (" + toString(from) + ")");
  }
  const std::size_t n = in.size() / fi;
  if (out.size() != n * fo) {
    reject(std::string(kCall) + ": the output has " + std::to_string(out.size()) + " floats, expected " +
           std::to_string(n * fo) + " for " + std::to_string(n) + " rotations (" + toString(to) + ")");
  }
  requireApart(kCall, "the input", in.data(), in.size_bytes(), "the output", out.data(), out.size_bytes(), true);
  std::vector<Dispatch> ops;
  if (!gimbalLock.empty()) {
    if (to.format != RotationFormat::Euler) reject("convert: gimbal-lock flags need an Euler output");
    requireSize(kCall, "gimbalLock", gimbalLock.size(), n);
    requireApart(kCall, "gimbalLock", gimbalLock.data(), gimbalLock.size_bytes(), "the input", in.data(),
                 in.size_bytes(), false);
    requireApart(kCall, "gimbalLock", gimbalLock.data(), gimbalLock.size_bytes(), "the output", out.data(),
                 out.size_bytes(), false);
    iface::ConvertParams f = p;
    f.to = iface::kRotGimbalFlag;
    ops.push_back(convertDispatch(f, in.data(), fi, gimbalLock.data(), sizeof(std::uint32_t), n));
  }
  if (n > 0) ops.push_back(convertDispatch(p, in.data(), fi, out.data(), fo * sizeof(float), n));
  return ops;
}

Dispatch quatOp(const char* call, std::span<const glm::quat> q, std::span<glm::quat> out, std::uint32_t options) {
  requireSize(call, "the output", out.size(), q.size());
  requireApart(call, "the input", q.data(), q.size_bytes(), "the output", out.data(), out.size_bytes(), true);
  iface::ConvertParams p{};
  p.from = iface::kRotQuatXyzw;
  p.to = iface::kRotQuatXyzw;
  p.axes = 2u | 1u << 4 | 0u << 8 | 4096u;
  p.options = options;
  return convertDispatch(p, reinterpret_cast<const float*>(q.data()), 4, out.data(), sizeof(glm::quat), q.size());
}

Dispatch pairOp(const char* call, std::uint32_t op, const void* a, std::size_t na, const void* b, std::size_t nb,
                std::size_t inBytes, void* out, std::size_t nOut, std::size_t outBytes) {
  requireSize(call, "b", nb, na);
  requireSize(call, "the output", nOut, na);
  requireApart(call, "a", a, na * inBytes, "the output", out, nOut * outBytes, inBytes == outBytes);
  requireApart(call, "b", b, nb * inBytes, "the output", out, nOut * outBytes, inBytes == outBytes);
  Dispatch d;
  d.kernel = KernelId::QuatPair;
  d.count = na;
  gpu::setParams<KernelId::QuatPair>(d.push, {op, 0u, 0u, 0u});
  d.arrays[iface::kBindingOut] = {nullptr, out, static_cast<std::uint32_t>(outBytes)};
  d.arrays[iface::kBindingIn0] = {a, nullptr, static_cast<std::uint32_t>(inBytes)};
  d.arrays[iface::kBindingIn1] = {b, nullptr, static_cast<std::uint32_t>(inBytes)};
  return d;
}

Dispatch angleOp(std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<float> out) {
  return pairOp("angleBetween", iface::kPairAngleBetween, a.data(), a.size(), b.data(), b.size(), sizeof(glm::quat),
                out.data(), out.size(), sizeof(float));
}

Dispatch betweenOp(std::span<const glm::vec3> u, std::span<const glm::vec3> v, std::span<glm::quat> out) {
  return pairOp("rotationBetween", iface::kPairRotationBetween, u.data(), u.size(), v.data(), v.size(),
                sizeof(glm::vec3), out.data(), out.size(), sizeof(glm::quat));
}

}  // namespace

bool parseRotationLayout(std::string_view text, RotationLayout& out, std::string& error) {
  RotationLayout l;
  if (text == "quat-xyzw") {
    l.format = RotationFormat::QuatXyzw;
  } else if (text == "quat-wxyz") {
    l.format = RotationFormat::QuatWxyz;
  } else if (text == "matrix") {
    l.format = RotationFormat::Matrix;
  } else if (text == "rotvec") {
    l.format = RotationFormat::RotVec;
  } else if (text == "axis-angle-deg" || text == "axis-angle-rad") {
    l.format = RotationFormat::AxisAngle;
    l.degrees = text == "axis-angle-deg";
  } else if (text.starts_with("euler-deg:") || text.starts_with("euler-rad:")) {
    l.format = RotationFormat::Euler;
    l.degrees = text.starts_with("euler-deg:");
    std::string_view seq = text.substr(10);
    bool intrinsic = true;
    if (seq.starts_with("e:") || seq.starts_with("i:")) {
      intrinsic = seq[0] == 'i';
      seq.remove_prefix(2);
    }
    if (!ref::parseEulerSequence(seq, intrinsic, l.sequence)) {
      // Built by append, not `"'" + std::string(seq) + ...`: GCC 12 at -O3 sees a false
      // -Wrestrict there.
      error = std::string(1, '\'').append(seq).append(
          "' is not an Euler sequence (xyz, zyx, zxz, ...; prefix e: for extrinsic)");
      return false;
    }
  } else {
    error = std::string(1, '\'').append(text).append(
        "' is not a rotation format (quat-wxyz, quat-xyzw, matrix, rotvec, euler-deg:SEQ, euler-rad:SEQ, "
        "axis-angle-deg, axis-angle-rad)");
    return false;
  }
  out = l;
  return true;
}

std::string toString(const RotationLayout& l) {
  switch (l.format) {
    case RotationFormat::QuatXyzw: return "quat-xyzw";
    case RotationFormat::QuatWxyz: return "quat-wxyz";
    case RotationFormat::Matrix: return "matrix";
    case RotationFormat::RotVec: return "rotvec";
    case RotationFormat::AxisAngle: return l.degrees ? "axis-angle-deg" : "axis-angle-rad";
    case RotationFormat::Euler: {
      std::string s = l.degrees ? "euler-deg:" : "euler-rad:";
      s += l.sequence.intrinsic ? "i:" : "e:";
      for (int a : l.sequence.axes) s += static_cast<char>('x' + a);
      return s;
    }
  }
  return "unknown";
}

void Engine::convert(const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
                     std::span<float> out, std::span<std::uint32_t> gimbalLock) {
  for (const Dispatch& d : convertOps(from, in, to, out, gimbalLock)) impl_->run(d);
}

Future Engine::convertAsync(const RotationLayout& from, std::span<const float> in, const RotationLayout& to,
                            std::span<float> out, std::span<std::uint32_t> gimbalLock) {
  std::vector<Dispatch> ops;
  try {
    ops = convertOps(from, in, to, out, gimbalLock);
  } catch (...) {
    return Impl::failed(std::current_exception());
  }
  return impl_->submitWork([impl = impl_.get(), ops = std::move(ops)] {
    for (const Dispatch& d : ops) impl->run(d);
  });
}

#define VKROT_CONVERT_OP(SYNC, ASYNC, PARAMS, MAKE)                       \
  void Engine::SYNC PARAMS { impl_->run(MAKE); }                         \
  Future Engine::ASYNC PARAMS { return impl_->submit([&] { return MAKE; }); }

VKROT_CONVERT_OP(normalize, normalizeAsync, (std::span<const glm::quat> q, std::span<glm::quat> out),
                 quatOp("normalize", q, out, 0u))
VKROT_CONVERT_OP(conjugate, conjugateAsync, (std::span<const glm::quat> q, std::span<glm::quat> out),
                 quatOp("conjugate", q, out, iface::kConvConjugate))
VKROT_CONVERT_OP(inverse, inverseAsync, (std::span<const glm::quat> q, std::span<glm::quat> out),
                 quatOp("inverse", q, out, iface::kConvInverse))
VKROT_CONVERT_OP(angleBetween, angleBetweenAsync,
                 (std::span<const glm::quat> a, std::span<const glm::quat> b, std::span<float> out),
                 angleOp(a, b, out))
VKROT_CONVERT_OP(rotationBetween, rotationBetweenAsync,
                 (std::span<const glm::vec3> u, std::span<const glm::vec3> v, std::span<glm::quat> out),
                 betweenOp(u, v, out))

#undef VKROT_CONVERT_OP

}  // namespace vkrot
