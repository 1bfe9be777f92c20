// Deskew's per-point times -> tau: inline in the request or in a shared region (decode.hpp).
#include <cmath>
#include <cstring>
#include <type_traits>

#include "decode.hpp"
#include "vkrot/error.hpp"

namespace vkrot::service {
namespace {

// (Not `invalid`, as in decode.cpp: the two may share one unity-build source.)
[[noreturn]] void invalidTimes(std::string_view field, const std::string& why) {
  throw Error(Error::Kind::InvalidArgument, std::string(field) + ": " + why);
}

}  // namespace

std::size_t timeBytes(v1::TimeEncoding encoding) {
  switch (encoding) {
    case v1::TIME_F32_SECONDS: return 4;
    case v1::TIME_F64_SECONDS: return 8;
    case v1::TIME_U32_NANOSECONDS: return 4;
    default: return 0;
  }
}

TimeBytes inlineDeskewTimes(const v1::DeskewRequest& request) {
  switch (request.times_case()) {
    case v1::DeskewRequest::kTimesF32: return {request.times_f32(), v1::TIME_F32_SECONDS, "times_f32"};
    case v1::DeskewRequest::kTimesF64: return {request.times_f64(), v1::TIME_F64_SECONDS, "times_f64"};
    case v1::DeskewRequest::kTimesU32Ns:
      return {request.times_u32_ns(), v1::TIME_U32_NANOSECONDS, "times_u32_ns"};
    default: invalidTimes("times", "none set (times_f32, times_f64, times_u32_ns or shared_times)");
  }
}

namespace {

// tau[i] = (s_i - t0) / span for times of type T read unaligned from `bytes`; s_i = base +
// ns * 1e-9 for nanoseconds (`base` is then base_time - t0, and t0 is 0). The division is a
// product with 1 / span in double, within 2 ulp of the quotient in double: the float tau is the
// exact quotient rounded, or its neighbour (the deskew bound allows eps |tau| for tau's
// rounding). tests/service/decode_test.cpp checks that over 1 M random times per encoding,
// where it also equalled the division's float in every case. A division per point cost about a
// third of a shared-memory frame's time on the server.
template <class T>
void tauOf(std::string_view bytes, double t0, double span, double base, std::vector<float>& tau) {
  const char* p = bytes.data();
  const double inv = 1.0 / span;
  for (std::size_t i = 0; i < tau.size(); ++i) {
    T s;
    std::memcpy(&s, p + i * sizeof(T), sizeof(T));
    if constexpr (std::is_same_v<T, std::uint32_t>) {
      tau[i] = static_cast<float>((base + double(s) * 1e-9) * inv);
    } else {
      tau[i] = static_cast<float>((double(s) - t0) * inv);
    }
  }
}

}  // namespace

std::vector<float> deskewTau(const v1::DeskewRequest& request, const TimeBytes& times, std::size_t count) {
  const double t0 = request.start_time(), t1 = request.end_time();
  if (!std::isfinite(t0)) invalidTimes("start_time", "not finite");
  if (!std::isfinite(t1)) invalidTimes("end_time", "not finite");
  if (t0 == t1) invalidTimes("end_time", "must differ from start_time");
  if (!std::isfinite(request.base_time())) invalidTimes("base_time", "not finite");
  const double span = t1 - t0;
  static constexpr const char* kWhat[] = {"", "float32 seconds per point", "float64 seconds per point",
                                          "uint32 nanoseconds per point"};
  const std::size_t size = timeBytes(times.encoding);
  if (size == 0) invalidTimes(times.field, "unknown time encoding " + std::to_string(int(times.encoding)));
  const std::size_t n = elementCount(times.bytes.size(), size, times.field, kWhat[times.encoding]);
  if (n != count) invalidTimes(times.field, std::to_string(n) + " times for " + std::to_string(count) + " points");
  std::vector<float> tau(n);
  switch (times.encoding) {
    case v1::TIME_F32_SECONDS: tauOf<float>(times.bytes, t0, span, 0, tau); break;
    case v1::TIME_F64_SECONDS: tauOf<double>(times.bytes, t0, span, 0, tau); break;
    default: tauOf<std::uint32_t>(times.bytes, 0, span, request.base_time() - t0, tau); break;
  }
  return tau;
}

std::vector<float> decodeDeskewTimes(const v1::DeskewRequest& request, std::size_t count) {
  return deskewTau(request, inlineDeskewTimes(request), count);
}

}  // namespace vkrot::service
