#include "ops.hpp"

#include <grpcpp/support/status.h>

#include "decode.hpp"
#include "vkrot/error.hpp"
#include "vkrot/reference.hpp"

namespace vkrot::service {
namespace {

[[noreturn]] void invalid(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, message);
}

// Shared memory is only for the server's own Unix-socket peers: PERMISSION_DENIED naming
// `field` otherwise.
void requireSharedAccess(const SharedAccess& access, const char* field) {
  if (!access.regions || !access.peer) {
    throw StatusError{grpc::StatusCode::PERMISSION_DENIED,
                      std::string(field) + ": shared memory is only for clients on the server's Unix socket"};
  }
}

// `bytes` bytes at `offset` of the peer's region `id` (RegionRegistry::view), its refusals as
// their status codes naming `field`.
RegionRegistry::View regionView(const SharedAccess& access, const char* field, std::uint64_t id,
                                std::uint64_t offset, std::uint64_t bytes) {
  requireSharedAccess(access, field);
  try {
    return access.regions->view(id, offset, bytes, *access.peer);
  } catch (const RegionError& e) {
    throw StatusError{regionStatusCode(e), std::string(field) + ": " + e.what()};
  }
}

template <class Request>
PointBuffer inputOf(Request& request, const SharedAccess& access) {
  switch (request.input_case()) {
    case Request::kPoints: return decodePoints(request.mutable_points(), "points");
    case Request::kShared: {
      const v1::SharedPoints& s = request.shared();
      requireSharedAccess(access, "shared");
      const std::size_t element = layoutBytes(s.layout());
      if (element == 0) {
        invalid(s.layout() == v1::POINT_LAYOUT_UNSPECIFIED
                    ? "shared.layout: unset (POINT_LAYOUT_UNSPECIFIED): name XYZ_F32, XYZW_F32 or XYZ_F64"
                    : "shared.layout: unknown value " + std::to_string(static_cast<int>(s.layout())));
      }
      if (s.count() > (std::uint64_t(1) << 40) / element) invalid("shared.count: too large");
      RegionRegistry::View view = regionView(access, "shared", s.region_id(), s.offset(), s.count() * element);
      return decodeSharedPoints(view.data, s.count(), s.layout(), view.keepAlive);
    }
    default: invalid("input: none set (points or shared)");
  }
}

// Deskew's tau from its times: inline, or read once from a shared region (the same access
// rules as shared points: the Unix socket, the registering uid, within the region's bounds).
std::vector<float> deskewTauOf(const v1::DeskewRequest& request, std::size_t count, const SharedAccess& access) {
  if (request.times_case() != v1::DeskewRequest::kSharedTimes) return decodeDeskewTimes(request, count);
  const v1::SharedTimes& s = request.shared_times();
  requireSharedAccess(access, "shared_times");
  const std::size_t element = timeBytes(s.encoding());
  if (element == 0) {
    invalid(s.encoding() == v1::TIME_ENCODING_UNSPECIFIED
                ? "shared_times.encoding: unset (TIME_ENCODING_UNSPECIFIED): name TIME_F32_SECONDS, "
                  "TIME_F64_SECONDS or TIME_U32_NANOSECONDS"
                : "shared_times.encoding: unknown value " + std::to_string(static_cast<int>(s.encoding())));
  }
  const RegionRegistry::View view =
      regionView(access, "shared_times", s.region_id(), s.offset(), std::uint64_t(count) * element);
  const TimeBytes times{std::string_view(reinterpret_cast<const char*>(view.data), count * element),
                        s.encoding(), "shared_times"};
  return deskewTau(request, times, count);
}

glm::quat toFloat(const glm::dquat& q) { return glm::quat(q); }

}  // namespace

int regionStatusCode(const RegionError& e) {
  switch (e.reason()) {
    case RegionError::Reason::Invalid: return grpc::StatusCode::INVALID_ARGUMENT;
    case RegionError::Reason::NotFound: return grpc::StatusCode::NOT_FOUND;
    case RegionError::Reason::PermissionDenied: return grpc::StatusCode::PERMISSION_DENIED;
    case RegionError::Reason::OutOfRange: return grpc::StatusCode::OUT_OF_RANGE;
    case RegionError::Reason::Exhausted: return grpc::StatusCode::RESOURCE_EXHAUSTED;
  }
  return grpc::StatusCode::INVALID_ARGUMENT;
}

void runRotate(Engine& engine, v1::RotateRequest& request, v1::PointsResponse* response,
               const SharedAccess& shared) {
  const PointBuffer in = inputOf(request, shared);
  const RotateSpec spec = decodeRotation(request, in.count);
  PointOutput out(in, response);
  if (const auto* u = std::get_if<UniformQuat>(&spec)) {
    engine.rotate(toFloat(u->q), in.span(), out.span());
    out.finish([&](std::size_t, const glm::dvec3& o) { return ref::rotate(u->q, o); });
  } else if (const auto* a = std::get_if<AxisAngleValue>(&spec)) {
    engine.rotateAxisAngle(a->axis, a->angle, in.span(), out.span());
    out.finish([&](std::size_t, const glm::dvec3& o) { return ref::rodriguesRotate(a->axis, a->angle, o); });
  } else if (const auto* q = std::get_if<PerPointQuats>(&spec)) {
    engine.rotate(std::span<const glm::quat>(q->q), in.span(), out.span());
    out.finish([&](std::size_t i, const glm::dvec3& o) { return ref::rotate(glm::dquat(q->q[i]), o); });
  } else {
    const auto& p = std::get<PerPointAxisAngles>(spec);
    engine.rotateAxisAngle(std::span<const glm::vec4>(p.a), in.span(), out.span());
    out.finish([&](std::size_t i, const glm::dvec3& o) {
      const glm::vec4& v = p.a[i];
      return ref::rodriguesRotate(glm::dvec3(v.x, v.y, v.z), double(v.w), o);
    });
  }
}

void runTransform(Engine& engine, v1::TransformRequest& request, v1::PointsResponse* response,
               const SharedAccess& shared) {
  const PointBuffer in = inputOf(request, shared);
  if (!request.has_pose()) invalid("pose: not set");
  Pose pose = decodePose(request.pose(), "pose");
  const glm::dvec3 centre = decodeVector3(request.center(), "center");
  // p' = R (p - c) + c + t
  pose.translation += centre - pose.rotate(centre);
  PointOutput out(in, response);
  if (in.isDouble()) {
    engine.transform(Pose::fromRotation(pose.rotation), in.span(), out.span());
    out.finish([&](std::size_t, const glm::dvec3& o) { return pose.apply(o); });
  } else {
    engine.transform(pose, in.span(), out.span());
    out.finish({});
  }
}

void runDeskew(Engine& engine, v1::DeskewRequest& request, v1::PointsResponse* response,
               const SharedAccess& shared) {
  const PointBuffer in = inputOf(request, shared);
  if (!request.has_start()) invalid("start: not set");
  if (!request.has_end()) invalid("end: not set");
  const Pose start = decodePose(request.start(), "start");
  const Pose end = decodePose(request.end(), "end");
  const std::vector<float> tau = deskewTauOf(request, in.count, shared);
  PointOutput out(in, response);
  if (in.isDouble()) {
    // The device rotates r = p - o by R(tau); the host adds R(tau) o + t(tau) in double.
    engine.transformInterpolated(start, end, tau, in.span(), out.span(), true);
    Pose a = start, b = end;
    if (request.rotate_only()) a.translation = b.translation = glm::dvec3(0.0);
    const PoseArc arc(a, b);
    const glm::dvec3* lastOffset = nullptr;
    PoseArc::Point point;
    out.finish([&](std::size_t i, const glm::dvec3& o) {
      if (lastOffset != &o) {
        point = arc.point(o);
        lastOffset = &o;
      }
      return arc.at(point, double(tau[i]));
    });
  } else {
    engine.transformInterpolated(start, end, tau, in.span(), out.span(), request.rotate_only());
    out.finish({});
  }
}

void runSlerp(Engine& engine, const v1::SlerpRequest& request, v1::QuaternionsResponse* response) {
  checkOrder(request.order(), "order");
  if (request.path() != v1::SLERP_PATH_SHORTEST && request.path() != v1::SLERP_PATH_DIRECT) {
    invalid("path: unknown value " + std::to_string(static_cast<int>(request.path())));
  }
  const SlerpPath path = request.path() == v1::SLERP_PATH_DIRECT ? SlerpPath::Direct : SlerpPath::Shortest;
  std::vector<glm::quat> result;
  if (request.has_element_wise()) {
    const auto& e = request.element_wise();
    const auto q0 = decodeQuaternionArray(e.q0(), request.order(), "element_wise.q0");
    const auto q1 = decodeQuaternionArray(e.q1(), request.order(), "element_wise.q1");
    const auto t = decodeFloatArray(e.t(), "element_wise.t");
    if (q1.size() != q0.size()) {
      invalid("element_wise.q1: " + std::to_string(q1.size()) + " quaternions for " +
              std::to_string(q0.size()) + " in q0");
    }
    if (t.size() != q0.size()) {
      invalid("element_wise.t: " + std::to_string(t.size()) + " values for " +
              std::to_string(q0.size()) + " quaternions");
    }
    result.resize(q0.size());
    engine.slerp(q0, q1, t, result, path);
  } else if (request.has_arc()) {
    const auto& a = request.arc();
    if (!a.has_q0()) invalid("arc.q0: not set");
    if (!a.has_q1()) invalid("arc.q1: not set");
    const glm::dquat q0 = decodeQuaternion(a.q0(), "arc.q0");
    const glm::dquat q1 = decodeQuaternion(a.q1(), "arc.q1");
    const auto t = decodeFloatArray(a.t(), "arc.t");
    result.resize(t.size());
    engine.slerp(toFloat(q0), toFloat(q1), t, result, path);
  } else {
    invalid("mode: none set (element_wise or arc)");
  }
  response->set_order(request.order());
  response->set_count(result.size());
  response->set_data(encodeQuaternionArray(result, request.order()));
}

void runCompose(Engine& engine, const v1::ComposeRequest& request, v1::QuaternionsResponse* response) {
  checkOrder(request.order(), "order");
  const auto a = decodeQuaternionArray(request.a(), request.order(), "a");
  std::vector<glm::quat> result(a.size());
  if (request.right_case() == v1::ComposeRequest::kB) {
    const auto b = decodeQuaternionArray(request.b(), request.order(), "b");
    if (b.size() != a.size()) {
      invalid("b: " + std::to_string(b.size()) + " quaternions for " + std::to_string(a.size()) + " in a");
    }
    engine.compose(a, b, result);
  } else if (request.right_case() == v1::ComposeRequest::kBOne) {
    const glm::dquat b = decodeQuaternion(request.b_one(), "b_one");
    engine.compose(a, toFloat(b), result);
  } else {
    invalid("right: none set (b or b_one)");
  }
  response->set_order(request.order());
  response->set_count(result.size());
  response->set_data(encodeQuaternionArray(result, request.order()));
}

}  // namespace vkrot::service
