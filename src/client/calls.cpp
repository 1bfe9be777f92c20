// vkrot::Client's point and quaternion calls: one unary RPC when the request fits the unary
// limit, else the streaming RPC in chunks (Rotate, Transform, Deskew) or several unary calls
// (Slerp, Compose, which have no stream). A large unary point call goes at the wire level
// (wire.hpp), with one copy of its arrays each way instead of two.
#include <atomic>
#include <cstring>
#include <thread>
#include <type_traits>

#include "client_impl.hpp"
#include "wire.hpp"

namespace vkrot {
namespace {

using client::BytesField;
using client::BytesFields;
using client::check;
using client::invalid;

// Unary point calls with at least this many bytes of arrays go at the wire level.
constexpr std::size_t kWireBytes = 64 << 10;

// Puts `f`'s bytes into the request: into `fields`, for the wire-level path, else into the
// message with `set(data, size)`.
template <class Set>
void putBytes(BytesFields* fields, const BytesField& f, const Set& set) {
  if (fields) {
    fields->push_back(f);
  } else {
    set(f.data, f.size);
  }
}

constexpr std::uint64_t kSurelyUnary = (std::uint64_t(4) << 20) - (64 << 10);

bool fitsUnary(Client::Impl& impl, std::uint64_t bytes) {
  if (impl.options.maxUnaryBytes != 0) return bytes <= impl.options.maxUnaryBytes;
  return bytes <= kSurelyUnary || bytes <= impl.unaryLimit();
}

// Points as bytes: `count` points of `stride` bytes in `layout`.
struct InPoints {
  const char* data;
  std::size_t count;
  std::size_t stride;
  v1::PointLayout layout;
};
struct OutPoints {
  char* data;
  std::size_t count;
  std::size_t stride;
};

InPoints bytesOf(ConstPointSpan s) {
  return {reinterpret_cast<const char*>(s.data()), s.size(), s.stride() * sizeof(float),
          s.stride() == 3 ? v1::POINT_LAYOUT_XYZ_F32 : v1::POINT_LAYOUT_XYZW_F32};
}
OutPoints bytesOf(PointSpan s) {
  return {reinterpret_cast<char*>(s.data()), s.size(), s.stride() * sizeof(float)};
}
InPoints bytesOf(std::span<const glm::dvec3> s) {
  return {reinterpret_cast<const char*>(s.data()), s.size(), sizeof(glm::dvec3),
          v1::POINT_LAYOUT_XYZ_F64};
}
OutPoints bytesOf(std::span<glm::dvec3> s) {
  return {reinterpret_cast<char*>(s.data()), s.size(), sizeof(glm::dvec3)};
}

void requireSame(const InPoints& in, const OutPoints& out) {
  if (in.count != out.count) {
    invalid("the output has " + std::to_string(out.count) + " points, the input " +
            std::to_string(in.count));
  }
  if (in.stride != out.stride) invalid("the input and output point layouts differ");
}

// Where the points of a point call come from and go to: inline bytes, or a shared region.
struct PointIo {
  std::optional<InPoints> in;
  OutPoints out{nullptr, 0, 0};
  std::optional<RegionPoints> region;

  std::size_t count() const { return in ? in->count : region->count; }
  std::size_t bytesPerPoint() const { return in ? in->stride : 0; }

  // Puts points [begin, end) into `r`; inline bytes go to `fields` when it is given.
  template <class Req>
  void fill(Req& r, std::size_t begin, std::size_t end, BytesFields* fields) const {
    if (in) {
      v1::Points* p = r.mutable_points();
      p->set_layout(in->layout);
      putBytes(fields,
               {Req::kPointsFieldNumber, v1::Points::kDataFieldNumber, in->data + begin * in->stride,
                (end - begin) * in->stride},
               [&](const char* d, std::size_t n) { p->set_data(d, n); });
    } else {
      static constexpr std::size_t kStride[] = {12, 16, 24};
      v1::SharedPoints* s = r.mutable_shared();
      s->set_region_id(region->regionId);
      s->set_offset(region->offset + begin * kStride[static_cast<int>(region->layout)]);
      s->set_count(end - begin);
      s->set_layout(client::toProto(region->layout));
    }
  }

  // Checks one response for points [begin, end) and copies its points out.
  void take(const v1::PointsResponse& r, std::size_t begin, std::size_t end, const char* rpc) const {
    const std::string& data = r.points().data();
    checkResponse(r, data.size(), begin, end, rpc);
    if (in) std::memcpy(out.data + begin * out.stride, data.data(), data.size());
  }

  // Checks one response for points [begin, end), with `dataBytes` bytes of points.
  void checkResponse(const v1::PointsResponse& r, std::size_t dataBytes, std::size_t begin,
                     std::size_t end, const char* rpc) const {
    const std::size_t n = end - begin;
    if (r.count() != n) {
      throw ServiceError(Error::Kind::Io,
                         std::string("vkrot service ") + rpc + ": the response has " +
                             std::to_string(r.count()) + " points for a request of " +
                             std::to_string(n),
                         13);
    }
    if (in && dataBytes != n * out.stride) {
      throw ServiceError(Error::Kind::Io,
                         std::string("vkrot service ") + rpc + ": the response has " +
                             std::to_string(dataBytes) + " bytes of points for " +
                             std::to_string(n) + " points",
                         13);
    }
  }
};

PointIo inlineIo(const InPoints& in, const OutPoints& out) {
  requireSame(in, out);
  return PointIo{in, out, std::nullopt};
}
PointIo regionIo(const RegionPoints& region) {
  if (region.regionId == 0) invalid("the region id is 0 (not a registered region)");
  return PointIo{std::nullopt, {}, region};
}

// One unary point call at the wire level (wire.hpp), for inline points: `head` holds the
// request but its large bytes `fields`.
void wireCall(Client::Impl& impl, const char* rpc, const google::protobuf::MessageLite& head,
              const BytesFields& fields, const PointIo& io) {
  auto ctx = impl.context();
  const grpc::ByteBuffer request = client::encodeRequest(head, fields);
  grpc::CompletionQueue cq;
  const std::string method =
      std::string("/") + v1::RotationService::service_full_name() + "/" + rpc;
  const auto call = impl.generic->PrepareUnaryCall(ctx.get(), method, request, &cq);
  call->StartCall();
  grpc::ByteBuffer response;
  grpc::Status status;
  int finished = 0;
  call->Finish(&response, &status, &finished);
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);  // the one event: the call's end
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  check(status, rpc);
  const auto scanned = client::scanPointsResponse(response);
  if (!scanned) {
    throw ServiceError(Error::Kind::Io,
                       std::string("vkrot service ") + rpc +
                           ": the response is not a valid PointsResponse message",
                       13);
  }
  io.checkResponse(scanned->head, scanned->dataBytes, 0, io.count(), rpc);
  client::copyPointsData(response, *scanned, io.out.data);
}

// One point call: `prototype` holds everything but the points; `extra(r, begin, end, fields)`
// adds the per-point arrays other than the points (bytesPerPoint bytes each), into `fields`
// when it is given.
template <class Req, class Unary, class Stream, class Extra>
void pointCall(Client::Impl& impl, const char* rpc, const char* streamRpc, const Req& prototype,
               const PointIo& io,
               std::size_t extraBytesPerPoint, const Extra& extra, Unary unary, Stream stream) {
  const std::size_t n = io.count();
  const std::size_t perPoint = io.bytesPerPoint() + extraBytesPerPoint;
  const auto make = [&](std::size_t begin, std::size_t end) {
    Req r = prototype;
    io.fill(r, begin, end, nullptr);
    extra(r, begin, end, nullptr);
    return r;
  };
  const std::uint64_t bytes = std::uint64_t(n) * perPoint;
  if (io.in && bytes >= kWireBytes && fitsUnary(impl, bytes)) {
    Req head = prototype;
    BytesFields fields;
    io.fill(head, 0, n, &fields);
    extra(head, 0, n, &fields);
    wireCall(impl, rpc, head, fields, io);
    return;
  }
  if (perPoint == 0 || fitsUnary(impl, bytes)) {
    auto ctx = impl.context();
    v1::PointsResponse response;
    check(unary(ctx.get(), make(0, n), &response), rpc);
    io.take(response, 0, n, rpc);
    return;
  }
  const std::size_t chunk = std::max<std::size_t>(1, impl.options.chunkBytes / perPoint);
  auto ctx = impl.context();
  auto rw = stream(ctx.get());
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::size_t begin = 0; begin < n && !stop; begin += chunk) {
      if (!rw->Write(make(begin, std::min(n, begin + chunk)))) break;
    }
    rw->WritesDone();
  });
  std::exception_ptr failure;
  std::size_t done = 0;
  try {
    v1::PointsResponse response;
    while (done < n && rw->Read(&response)) {
      const std::size_t end = std::min(n, done + chunk);
      io.take(response, done, end, streamRpc);
      done = end;
    }
  } catch (...) {
    failure = std::current_exception();
  }
  if (failure) {
    stop = true;
    ctx->TryCancel();
  }
  // A stream the server ended early fails the writer's next Write, so the join returns.
  writer.join();
  const grpc::Status status = rw->Finish();
  if (failure) std::rethrow_exception(failure);
  check(status, streamRpc);
  if (done < n) {
    throw ServiceError(Error::Kind::Io,
                       std::string("vkrot service ") + streamRpc + ": the stream ended after " +
                           std::to_string(done) + " of " + std::to_string(n) + " points",
                       13);
  }
}

const auto kNoExtra = [](auto&, std::size_t, std::size_t, BytesFields*) {};

void rotateCall(Client::Impl& impl, const v1::RotateRequest& prototype, const PointIo& io,
                std::size_t extraBytes = 0,
                const std::function<void(v1::RotateRequest&, std::size_t, std::size_t,
                                         BytesFields*)>& extra = kNoExtra) {
  v1::RotationService::Stub& stub = *impl.stub;
  pointCall(
      impl, "Rotate", "RotateStream", prototype, io, extraBytes, extra,
      [&](grpc::ClientContext* c, const v1::RotateRequest& r, v1::PointsResponse* p) {
        return stub.Rotate(c, r, p);
      },
      [&](grpc::ClientContext* c) { return stub.RotateStream(c); });
}

v1::RotateRequest rotateRequest(const Client::Rotation& r) {
  v1::RotateRequest req;
  if (std::holds_alternative<glm::dquat>(r)) {
    client::setRotation(r, req.mutable_quaternion(), nullptr, nullptr, nullptr);
  } else if (std::holds_alternative<Client::AxisAngle>(r)) {
    client::setRotation(r, nullptr, req.mutable_axis_angle(), nullptr, nullptr);
  } else if (std::holds_alternative<Client::Matrix>(r)) {
    client::setRotation(r, nullptr, nullptr, req.mutable_matrix(), nullptr);
  } else {
    client::setRotation(r, nullptr, nullptr, nullptr, req.mutable_euler());
  }
  return req;
}

glm::dquat widen(const glm::quat& q) { return glm::dquat(q); }  // glm's component-wise conversion

void transformCall(Client::Impl& impl, const Pose& pose, const PointIo& io,
                   const std::optional<glm::dvec3>& center) {
  v1::TransformRequest req;
  client::toProto(pose, req.mutable_pose());
  if (center) {
    for (double c : {center->x, center->y, center->z}) req.add_center(c);
  }
  v1::RotationService::Stub& stub = *impl.stub;
  pointCall(
      impl, "Transform", "TransformStream", req, io, 0, kNoExtra,
      [&](grpc::ClientContext* c, const v1::TransformRequest& r, v1::PointsResponse* p) {
        return stub.Transform(c, r, p);
      },
      [&](grpc::ClientContext* c) { return stub.TransformStream(c); });
}

void deskewCall(Client::Impl& impl, const DeskewSpec& spec, const PointIo& io) {
  v1::DeskewRequest req;
  client::toProto(spec.start, req.mutable_start());
  client::toProto(spec.end, req.mutable_end());
  req.set_start_time(spec.startTime);
  req.set_end_time(spec.endTime);
  req.set_base_time(spec.times.baseTime);
  req.set_rotate_only(spec.rotateOnly);
  // Inline times add their bytes to each chunk; times in a region add none.
  std::size_t timeBytes = 0, times = 0;
  std::visit(
      [&](const auto& s) {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, RegionTimes>) {
          times = s.count;
        } else {
          timeBytes = sizeof(s[0]);
          times = s.size();
        }
      },
      spec.times.values);
  if (times != io.count()) {
    invalid("deskew: " + std::to_string(times) + " times for " + std::to_string(io.count()) +
            " points");
  }
  const auto extra = [&](v1::DeskewRequest& r, std::size_t begin, std::size_t end,
                         BytesFields* fields) {
    std::visit(
        [&](const auto& s) {
          using S = std::decay_t<decltype(s)>;
          if constexpr (std::is_same_v<S, RegionTimes>) {
            static constexpr std::uint64_t kBytes[] = {4, 8, 4};
            v1::SharedTimes* t = r.mutable_shared_times();
            t->set_region_id(s.regionId);
            t->set_offset(s.offset + begin * kBytes[static_cast<int>(s.encoding)]);
            t->set_encoding(client::toProto(s.encoding));
          } else {
            const char* p = reinterpret_cast<const char*>(s.data() + begin);
            const std::size_t bytes = (end - begin) * sizeof(s[0]);
            using T = std::decay_t<decltype(s[0])>;
            if constexpr (std::is_same_v<T, float>) {
              putBytes(fields, {v1::DeskewRequest::kTimesF32FieldNumber, 0, p, bytes},
                       [&](const char* d, std::size_t b) { r.set_times_f32(d, b); });
            } else if constexpr (std::is_same_v<T, double>) {
              putBytes(fields, {v1::DeskewRequest::kTimesF64FieldNumber, 0, p, bytes},
                       [&](const char* d, std::size_t b) { r.set_times_f64(d, b); });
            } else {
              putBytes(fields, {v1::DeskewRequest::kTimesU32NsFieldNumber, 0, p, bytes},
                       [&](const char* d, std::size_t b) { r.set_times_u32_ns(d, b); });
            }
          }
        },
        spec.times.values);
  };
  v1::RotationService::Stub& stub = *impl.stub;
  pointCall(
      impl, "Deskew", "DeskewStream", req, io, timeBytes, extra,
      [&](grpc::ClientContext* c, const v1::DeskewRequest& r, v1::PointsResponse* p) {
        return stub.Deskew(c, r, p);
      },
      [&](grpc::ClientContext* c) { return stub.DeskewStream(c); });
}

// Slerp and Compose: unary calls of at most the unary limit each; `call(begin, end, response)`
// makes the call for elements [begin, end).
template <class Call>
void quatCall(Client::Impl& impl, const char* rpc, std::size_t n, std::size_t bytesPerElement,
              std::span<glm::quat> out, const Call& call) {
  std::size_t piece = n == 0 ? 1 : n;
  if (!fitsUnary(impl, std::uint64_t(n) * bytesPerElement)) {
    piece = std::max<std::size_t>(1, impl.options.chunkBytes / bytesPerElement);
  }
  std::size_t begin = 0;
  do {
    const std::size_t end = std::min(n, begin + piece);
    v1::QuaternionsResponse r;
    auto ctx = impl.context();
    check(call(ctx.get(), begin, end, &r), rpc);
    const std::size_t count = end - begin;
    if (r.count() != count || r.data().size() != count * sizeof(glm::quat) ||
        r.order() != v1::QUAT_ORDER_XYZW) {
      throw ServiceError(Error::Kind::Io,
                         std::string("vkrot service ") + rpc + ": the response has " +
                             std::to_string(r.count()) + " quaternions (" +
                             std::to_string(r.data().size()) + " bytes) for a request of " +
                             std::to_string(count),
                         13);
    }
    std::memcpy(out.data() + begin, r.data().data(), r.data().size());
    begin = end;
  } while (begin < n);
}

// The extra of a Rotate with one element of `s` per point: elements [begin, end) into the
// `data` field of the message `mutableMessage(r)` returns, request field `field`.
template <class T, class Mutable>
auto perPointArray(std::span<const T> s, std::uint32_t field, Mutable mutableMessage) {
  return [s, field, mutableMessage](v1::RotateRequest& r, std::size_t begin, std::size_t end,
                                     BytesFields* fields) {
    auto* m = mutableMessage(r);
    putBytes(fields,
             {field, std::decay_t<decltype(*m)>::kDataFieldNumber,
              reinterpret_cast<const char*>(s.data() + begin), (end - begin) * sizeof(T)},
             [&](const char* d, std::size_t b) { m->set_data(d, b); });
  };
}

template <class T>
std::string bytes(std::span<const T> s, std::size_t begin, std::size_t end) {
  return std::string(reinterpret_cast<const char*>(s.data() + begin), (end - begin) * sizeof(T));
}

v1::SlerpPath toProto(SlerpPath p) {
  return p == SlerpPath::Direct ? v1::SLERP_PATH_DIRECT : v1::SLERP_PATH_SHORTEST;
}

}  // namespace

// ---- Rotate

void Client::rotate(const glm::quat& q, ConstPointSpan in, PointSpan out) {
  rotate(Rotation(widen(q)), in, out);
}

void Client::rotate(const glm::quat& q, PointSpan points) { rotate(q, points, points); }

void Client::rotate(const Rotation& r, ConstPointSpan in, PointSpan out) {
  rotateCall(*impl_, rotateRequest(r), inlineIo(bytesOf(in), bytesOf(out)));
}

void Client::rotate(const Rotation& r, std::span<const glm::dvec3> in, std::span<glm::dvec3> out) {
  rotateCall(*impl_, rotateRequest(r), inlineIo(bytesOf(in), bytesOf(out)));
}

void Client::rotate(const Rotation& r, const RegionPoints& points) {
  rotateCall(*impl_, rotateRequest(r), regionIo(points));
}

void Client::rotate(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out) {
  if (q.size() != in.size()) {
    invalid("rotate: " + std::to_string(q.size()) + " quaternions for " +
            std::to_string(in.size()) + " points");
  }
  v1::RotateRequest req;
  req.mutable_per_point_quaternions()->set_order(v1::QUAT_ORDER_XYZW);
  rotateCall(*impl_, req, inlineIo(bytesOf(in), bytesOf(out)), sizeof(glm::quat),
             perPointArray(q, v1::RotateRequest::kPerPointQuaternionsFieldNumber,
                           [](v1::RotateRequest& r) { return r.mutable_per_point_quaternions(); }));
}

void Client::rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in,
                             PointSpan out) {
  rotate(Rotation(AxisAngle{axis, angle}), in, out);
}

void Client::rotateAxisAngle(std::span<const glm::vec4> axisAngle, ConstPointSpan in,
                             PointSpan out) {
  if (axisAngle.size() != in.size()) {
    invalid("rotateAxisAngle: " + std::to_string(axisAngle.size()) + " axis-angles for " +
            std::to_string(in.size()) + " points");
  }
  v1::RotateRequest req;
  req.mutable_per_point_axis_angles();
  rotateCall(*impl_, req, inlineIo(bytesOf(in), bytesOf(out)), sizeof(glm::vec4),
             perPointArray(axisAngle, v1::RotateRequest::kPerPointAxisAnglesFieldNumber,
                           [](v1::RotateRequest& r) { return r.mutable_per_point_axis_angles(); }));
}

// ---- Transform, Deskew

void Client::transform(const Pose& pose, ConstPointSpan in, PointSpan out,
                       std::optional<glm::dvec3> center) {
  transformCall(*impl_, pose, inlineIo(bytesOf(in), bytesOf(out)), center);
}

void Client::transform(const Pose& pose, std::span<const glm::dvec3> in, std::span<glm::dvec3> out,
                       std::optional<glm::dvec3> center) {
  transformCall(*impl_, pose, inlineIo(bytesOf(in), bytesOf(out)), center);
}

void Client::transform(const Pose& pose, const RegionPoints& points,
                       std::optional<glm::dvec3> center) {
  transformCall(*impl_, pose, regionIo(points), center);
}

void Client::deskew(const DeskewSpec& spec, ConstPointSpan in, PointSpan out) {
  deskewCall(*impl_, spec, inlineIo(bytesOf(in), bytesOf(out)));
}

void Client::deskew(const DeskewSpec& spec, std::span<const glm::dvec3> in,
                    std::span<glm::dvec3> out) {
  deskewCall(*impl_, spec, inlineIo(bytesOf(in), bytesOf(out)));
}

void Client::deskew(const DeskewSpec& spec, const RegionPoints& points) {
  deskewCall(*impl_, spec, regionIo(points));
}

// ---- Slerp, Compose

void Client::slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                   std::span<const float> t, std::span<glm::quat> out, SlerpPath path) {
  if (q1.size() != q0.size() || t.size() != q0.size() || out.size() != q0.size()) {
    invalid("slerp: q0, q1, t and out have " + std::to_string(q0.size()) + ", " +
            std::to_string(q1.size()) + ", " + std::to_string(t.size()) + " and " +
            std::to_string(out.size()) + " elements");
  }
  quatCall(*impl_, "Slerp", q0.size(), 2 * sizeof(glm::quat) + sizeof(float), out,
           [&](grpc::ClientContext* c, std::size_t b, std::size_t e, v1::QuaternionsResponse* r) {
             v1::SlerpRequest req;
             req.set_order(v1::QUAT_ORDER_XYZW);
             req.set_path(toProto(path));
             auto* ew = req.mutable_element_wise();
             ew->set_q0(bytes(q0, b, e));
             ew->set_q1(bytes(q1, b, e));
             ew->set_t(bytes(t, b, e));
             return impl_->stub->Slerp(c, req, r);
           });
}

void Client::slerp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                   std::span<glm::quat> out, SlerpPath path) {
  if (out.size() != t.size()) {
    invalid("slerp: " + std::to_string(t.size()) + " values of t for " +
            std::to_string(out.size()) + " outputs");
  }
  quatCall(*impl_, "Slerp", t.size(), sizeof(float), out,
           [&](grpc::ClientContext* c, std::size_t b, std::size_t e, v1::QuaternionsResponse* r) {
             v1::SlerpRequest req;
             req.set_order(v1::QUAT_ORDER_XYZW);
             req.set_path(toProto(path));
             auto* arc = req.mutable_arc();
             *arc->mutable_q0() = client::toProto(widen(q0));
             *arc->mutable_q1() = client::toProto(widen(q1));
             arc->set_t(bytes(t, b, e));
             return impl_->stub->Slerp(c, req, r);
           });
}

void Client::compose(std::span<const glm::quat> a, std::span<const glm::quat> b,
                     std::span<glm::quat> out) {
  if (b.size() != a.size() || out.size() != a.size()) {
    invalid("compose: a, b and out have " + std::to_string(a.size()) + ", " +
            std::to_string(b.size()) + " and " + std::to_string(out.size()) + " elements");
  }
  quatCall(*impl_, "Compose", a.size(), 2 * sizeof(glm::quat), out,
           [&](grpc::ClientContext* c, std::size_t s, std::size_t e, v1::QuaternionsResponse* r) {
             v1::ComposeRequest req;
             req.set_order(v1::QUAT_ORDER_XYZW);
             req.set_a(bytes(a, s, e));
             req.set_b(bytes(b, s, e));
             return impl_->stub->Compose(c, req, r);
           });
}

void Client::compose(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out) {
  if (out.size() != a.size()) {
    invalid("compose: a and out have " + std::to_string(a.size()) + " and " +
            std::to_string(out.size()) + " elements");
  }
  quatCall(*impl_, "Compose", a.size(), sizeof(glm::quat), out,
           [&](grpc::ClientContext* c, std::size_t s, std::size_t e, v1::QuaternionsResponse* r) {
             v1::ComposeRequest req;
             req.set_order(v1::QUAT_ORDER_XYZW);
             req.set_a(bytes(a, s, e));
             *req.mutable_b_one() = client::toProto(widen(b));
             return impl_->stub->Compose(c, req, r);
           });
}

}  // namespace vkrot
