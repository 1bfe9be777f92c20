// Requests of vkrot.v1 -> the Engine's arguments, and results -> response bytes. Every check
// throws vkrot::Error(Kind::InvalidArgument) with a message naming the field and why (the
// service answers INVALID_ARGUMENT with it). Pure functions: no Engine, no gRPC.
//
// Points: float32 layouts are used in place (or copied when the bytes are not 4-byte aligned).
// float64 xyz is cut into runs of kOffsetRun points, each with an offset o in double (the
// centre of the run's bounding box when it lies farther from the origin than twice the box's
// half-diagonal, else 0); the engine works on r = float(p - o) and the host adds the transformed
// offset back in double (Pose::offsetFor), so map coordinates keep their precision.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/engine.hpp"
#include "vkrot/pose.hpp"
#include "vkrot/v1/rotation.pb.h"

namespace vkrot::service {

// Points per offset run of float64 data.
inline constexpr std::size_t kOffsetRun = 256;

// Bytes per element of a point layout (0 for UNSPECIFIED or unknown values).
std::size_t layoutBytes(v1::PointLayout layout);

// Element count of `bytes` of `elementBytes` each, or InvalidArgument naming `field` and `what`
// an element is.
std::size_t elementCount(std::size_t bytes, std::size_t elementBytes, std::string_view field,
                         std::string_view what);

// Points ready for the Engine.
struct PointBuffer {
  v1::PointLayout layout = v1::POINT_LAYOUT_UNSPECIFIED;
  std::size_t count = 0;
  std::uint32_t stride = 3;         // floats per point given to the engine
  const float* input = nullptr;     // count * stride floats
  std::vector<float> owned;         // float64 data as r = p - o, or a copy of misaligned bytes
  std::vector<glm::dvec3> offsets;  // float64 data: one offset per run of kOffsetRun points
  // Shared-memory input: the region's bytes (results are written back there) and what keeps
  // them mapped.
  std::byte* shared = nullptr;
  std::shared_ptr<void> keepAlive;
  // Inline float32 bytes used in place (`input` points into them) that the request gives up:
  // the result is written over them and moved into the response (PointOutput).
  std::string* reusable = nullptr;

  bool isDouble() const { return layout == v1::POINT_LAYOUT_XYZ_F64; }
  ConstPointSpan span() const;
  const glm::dvec3& offsetOf(std::size_t i) const { return offsets[i / kOffsetRun]; }
};

// Checks the layout and byte length of `points` (`field` names it in messages, e.g. "points").
PointBuffer decodePoints(const v1::Points& points, std::string_view field);
// The same for a request that gives up its bytes: float32 results are written over them and
// moved into the response, with no buffer of their own (PointBuffer::reusable).
PointBuffer decodePoints(v1::Points* points, std::string_view field);

// `count` points of `layout` at `data` (a shared-memory view, count * layoutBytes bytes).
PointBuffer decodeSharedPoints(std::byte* data, std::uint64_t count, v1::PointLayout layout,
                               std::shared_ptr<void> keepAlive);

// Where the engine writes its float results, and how they become the response's bytes.
class PointOutput {
 public:
  // Sizes response->points() for `in`: float32 layouts are written in place (over the
  // request's own bytes when `in` is reusable, then moved into the response by finish()).
  PointOutput(const PointBuffer& in, v1::PointsResponse* response);
  PointSpan span();
  // float64: result_i = float result + correction(i, offset of point i), written as float64.
  // float32: nothing to do (correction unused).
  void finish(const std::function<glm::dvec3(std::size_t, const glm::dvec3&)>& correction);

 private:
  const PointBuffer& in_;
  v1::PointsResponse* response_;
  float* target_ = nullptr;
  std::vector<float> scratch_;
};

// --- Rotations. Each checks its field: element counts, finiteness, non-zero.

// Normalised in double. Unset order, not 4 components, non-finite or zero: rejected.
glm::dquat decodeQuaternion(const v1::Quaternion& q, std::string_view field);

struct AxisAngleValue {
  glm::dvec3 axis{0.0, 0.0, 1.0};
  double angle = 0;
};
AxisAngleValue decodeAxisAngle(const v1::AxisAngle& a, std::string_view field);

// A 3x3 rotation or 4x4 rigid transform (Pose::fromMatrix); `allowTranslation` false rejects a
// 4x4 with a non-zero translation.
Pose decodeMatrix(const v1::Matrix& m, std::string_view field, bool allowTranslation);
Pose decodeEuler(const v1::Euler& e, std::string_view field);
// A whole pose: its rotation (required) and translation (0 or 3 values; none with a 4x4).
Pose decodePose(const v1::Pose& pose, std::string_view field);
// 0 values: zero; 3 values: the vector; anything else rejected.
glm::dvec3 decodeVector3(const google::protobuf::RepeatedField<double>& v, std::string_view field);

// The rotation of a Rotate request: one uniform rotation (a quaternion, or an axis-angle run by
// the Rodrigues kernel), or one per point.
struct UniformQuat {
  glm::dquat q;
};
struct PerPointQuats {
  std::vector<glm::quat> q;  // xyzw
};
struct PerPointAxisAngles {
  std::vector<glm::vec4> a;  // axis x, y, z, angle
};
using RotateSpec = std::variant<UniformQuat, AxisAngleValue, PerPointQuats, PerPointAxisAngles>;
// Checks the rotation against `count` points.
RotateSpec decodeRotation(const v1::RotateRequest& request, std::size_t count);

// --- Quaternion arrays: float32 x 4 per element in `order` -> xyzw.
std::vector<glm::quat> decodeQuaternionArray(std::string_view bytes, v1::QuatOrder order,
                                             std::string_view field);
// xyzw -> bytes in `order`.
std::string encodeQuaternionArray(std::span<const glm::quat> q, v1::QuatOrder order);
// float32 per element.
std::vector<float> decodeFloatArray(std::string_view bytes, std::string_view field);
// A named quaternion order (unset or unknown: rejected naming `field`).
void checkOrder(v1::QuatOrder order, std::string_view field);

// A Deskew's per-point times as little-endian bytes, inline in the request or in a shared
// region; `field` names them in messages.
struct TimeBytes {
  std::string_view bytes;
  v1::TimeEncoding encoding = v1::TIME_ENCODING_UNSPECIFIED;
  std::string field;
};
// Bytes per time of `encoding`; 0 for unset or unknown.
std::size_t timeBytes(v1::TimeEncoding encoding);
// The inline times of `request` (times_f32, times_f64 or times_u32_ns); InvalidArgument when
// none is set (shared_times is resolved by the caller, which holds the regions).
TimeBytes inlineDeskewTimes(const v1::DeskewRequest& request);
// Deskew's tau per point: (s_i - start_time) / (end_time - start_time), in double (as a
// product with the reciprocal: see decode_times.cpp), as float, each time read once. Checks
// the times, and that there is one per point of `count`.
std::vector<float> deskewTau(const v1::DeskewRequest& request, const TimeBytes& times, std::size_t count);
// deskewTau of the inline times.
std::vector<float> decodeDeskewTimes(const v1::DeskewRequest& request, std::size_t count);

}  // namespace vkrot::service
