// What the --max-pending-bytes tests (pending_memory_test.cpp, pending_stream_test.cpp) share:
// the gate's charges as server.cpp derives them, a Rotate request of points about the y axis,
// and the check of its response against the scalar reference.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "service/service_client.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::test {

// The gate's charges (server.cpp): twice gRPC's limit (4 F + 1 MiB) per message being read,
// 128 KiB per call waiting (and per stream between its chunks).
inline constexpr std::uint64_t kPendingMiB = std::uint64_t(1) << 20;
inline std::uint64_t readCharge(std::uint64_t maxMessageBytes) { return 2 * (4 * maxMessageBytes + kPendingMiB); }
inline constexpr std::uint64_t kWaitCharge = 128 * 1024;

inline vkrot::v1::RotateRequest rotateRequest(const std::vector<glm::vec3>& p, double angle = 0.25) {
  vkrot::v1::RotateRequest req;
  req.mutable_points()->set_layout(vkrot::v1::POINT_LAYOUT_XYZ_F32);
  req.mutable_points()->set_data(bytesOf(p));
  for (double a : {0.0, 1.0, 0.0}) req.mutable_axis_angle()->add_axis(a);
  req.mutable_axis_angle()->set_angle(angle);
  return req;
}

// Whether `resp` holds `p` rotated by rotateRequest's axis-angle (every 997th point checked
// against the scalar reference, 1e-4 absolute on clouds of scale 10: float32 rounding).
inline bool rotatedCorrectly(const std::vector<glm::vec3>& p, const vkrot::v1::PointsResponse& resp,
                             double angle = 0.25) {
  if (resp.points().data().size() != p.size() * 12) return false;
  const auto out = arrayOf<glm::vec3>(resp.points().data());
  const glm::quat q = glm::angleAxis(static_cast<float>(angle), glm::vec3(0, 1, 0));
  for (std::size_t i = 0; i < p.size(); i += 997) {
    const glm::vec3 want = ref::rotate(q, p[i]);
    if (glm::length(out[i] - want) > 1e-4f) return false;
  }
  return true;
}

// Whether `s` is the gate's refusal: RESOURCE_EXHAUSTED naming the flag.
inline bool refusedByTheCap(const grpc::Status& s) {
  return s.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED &&
         s.error_message().find("--max-pending-bytes") != std::string::npos;
}

// The server's stop log line's integer field `key` (in its stderr `err`), or -1.
inline long long stopField(const std::string& err, const std::string& key) {
  const std::size_t stop = err.find("{\"event\":\"stop\"");
  if (stop == std::string::npos) return -1;
  const std::size_t at = err.find("\"" + key + "\":", stop);
  if (at == std::string::npos) return -1;
  return std::atoll(err.c_str() + at + key.size() + 3);
}

}  // namespace vkrot::test
