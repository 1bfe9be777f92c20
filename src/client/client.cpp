// vkrot::Client: the channel, the error mapping, the proto conversions, Info and Empty, and the
// asynchronous twins.
#include "client_impl.hpp"

#include <atomic>

namespace vkrot {
namespace client {

void check(const grpc::Status& status, const char* rpc) {
  if (status.ok()) return;
  const grpc::StatusCode code = status.error_code();
  static constexpr const char* kNames[] = {
      "OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED", "NOT_FOUND",
      "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION",
      "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS",
      "UNAUTHENTICATED"};
  const int c = static_cast<int>(code);
  const std::string name = c >= 0 && c < 17 ? kNames[c] : "code " + std::to_string(c);
  const bool argument = code == grpc::StatusCode::INVALID_ARGUMENT ||
                        code == grpc::StatusCode::OUT_OF_RANGE ||
                        code == grpc::StatusCode::FAILED_PRECONDITION;
  throw ServiceError(argument ? Error::Kind::InvalidArgument : Error::Kind::Io,
                     std::string("vkrot service ") + rpc + ": " + name + ": " +
                         status.error_message(),
                     c);
}

void invalid(const std::string& message) {
  throw Error(Error::Kind::InvalidArgument, "vkrot::Client: " + message);
}

v1::Quaternion toProto(const glm::dquat& q) {
  v1::Quaternion out;
  out.set_order(v1::QUAT_ORDER_XYZW);
  for (double c : {q.x, q.y, q.z, q.w}) out.add_components(c);
  return out;
}

void setRotation(const Client::Rotation& r, v1::Quaternion* quaternion, v1::AxisAngle* axisAngle,
                 v1::Matrix* matrix, v1::Euler* euler) {
  if (const auto* q = std::get_if<glm::dquat>(&r)) {
    *quaternion = toProto(*q);
  } else if (const auto* aa = std::get_if<Client::AxisAngle>(&r)) {
    for (double c : {aa->axis.x, aa->axis.y, aa->axis.z}) axisAngle->add_axis(c);
    axisAngle->set_angle(aa->angle);
  } else if (const auto* m = std::get_if<Client::Matrix>(&r)) {
    for (double c : m->rowMajor) matrix->add_row_major(c);
  } else {
    const auto& e = std::get<Client::Euler>(r);
    euler->set_sequence(e.sequence);
    euler->set_intrinsic(e.intrinsic);
    for (double c : {e.angles.x, e.angles.y, e.angles.z}) euler->add_angles(c);
  }
}

void toProto(const Client::RigidPose& pose, v1::Pose* out) {
  const Client::Rotation& r = pose.rotation;
  if (std::holds_alternative<glm::dquat>(r)) {
    setRotation(r, out->mutable_quaternion(), nullptr, nullptr, nullptr);
  } else if (std::holds_alternative<Client::AxisAngle>(r)) {
    setRotation(r, nullptr, out->mutable_axis_angle(), nullptr, nullptr);
  } else if (std::holds_alternative<Client::Matrix>(r)) {
    setRotation(r, nullptr, nullptr, out->mutable_matrix(), nullptr);
  } else {
    setRotation(r, nullptr, nullptr, nullptr, out->mutable_euler());
  }
  const glm::dvec3& t = pose.translation;
  const bool matrix4 = std::holds_alternative<Client::Matrix>(r) &&
                       std::get<Client::Matrix>(r).rowMajor.size() == 16;
  if (t != glm::dvec3(0.0) || !matrix4) {
    for (double c : {t.x, t.y, t.z}) out->add_translation(c);
  }
}

void toProto(const Pose& pose, v1::Pose* out) {
  *out->mutable_quaternion() = toProto(pose.rotation);
  for (double c : {pose.translation.x, pose.translation.y, pose.translation.z}) {
    out->add_translation(c);
  }
}

v1::TimeEncoding toProto(TimeEncoding encoding) {
  switch (encoding) {
    case TimeEncoding::F32Seconds: return v1::TIME_F32_SECONDS;
    case TimeEncoding::F64Seconds: return v1::TIME_F64_SECONDS;
    case TimeEncoding::U32Nanoseconds: return v1::TIME_U32_NANOSECONDS;
  }
  return v1::TIME_ENCODING_UNSPECIFIED;
}

v1::PointLayout toProto(PointLayout layout) {
  switch (layout) {
    case PointLayout::XyzF32: return v1::POINT_LAYOUT_XYZ_F32;
    case PointLayout::XyzwF32: return v1::POINT_LAYOUT_XYZW_F32;
    case PointLayout::XyzF64: return v1::POINT_LAYOUT_XYZ_F64;
  }
  return v1::POINT_LAYOUT_UNSPECIFIED;
}

}  // namespace client

namespace {

std::shared_ptr<grpc::Channel> makeChannel(const ClientOptions& o) {
  const std::string& a = o.address;
  const bool unix = a.starts_with("unix:");
  if (a.empty() || (unix && a.size() == 5) || (!unix && a.rfind(':') == std::string::npos)) {
    client::invalid("the address '" + a + "' is neither unix:PATH nor host:port");
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(-1);
  args.SetMaxSendMessageSize(-1);
  // A connection of this client's own, not one shared with other Clients of the process (the
  // load generator's N clients are N connections).
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (!o.tlsRootCertsPem.empty()) {
    if (unix) client::invalid("TLS is for TCP addresses, not " + a);
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = o.tlsRootCertsPem;
    ssl.pem_cert_chain = o.tlsClientCertPem;
    ssl.pem_private_key = o.tlsClientKeyPem;
    creds = grpc::SslCredentials(ssl);
    if (!o.tlsServerName.empty()) args.SetSslTargetNameOverride(o.tlsServerName);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  return grpc::CreateCustomChannel(a, creds, args);
}

}  // namespace

Client::Impl::Impl(const ClientOptions& o)
    : options(o),
      channel(makeChannel(o)),
      stub(v1::RotationService::NewStub(channel)),
      generic(std::make_unique<grpc::GenericStub>(channel)) {
  if (o.chunkBytes == 0) client::invalid("chunkBytes must be at least 1");
  maxUnaryBytes = o.maxUnaryBytes;
}

std::unique_ptr<grpc::ClientContext> Client::Impl::context() const {
  auto c = std::make_unique<grpc::ClientContext>();
  if (options.timeout.count() > 0) c->set_deadline(std::chrono::system_clock::now() + options.timeout);
  return c;
}

std::uint64_t Client::Impl::unaryLimit() {
  std::lock_guard lock(limitMutex);
  if (maxUnaryBytes == 0) {
    auto ctx = context();
    v1::InfoResponse info;
    client::check(stub->Info(ctx.get(), v1::InfoRequest(), &info), "Info");
    const std::uint64_t server = info.limits().max_message_bytes();
    constexpr std::uint64_t kOverhead = 64 << 10;
    maxUnaryBytes = server > 2 * kOverhead ? server - kOverhead : kOverhead;
  }
  return maxUnaryBytes;
}

Client::Client(const ClientOptions& options) : impl_(std::make_shared<Impl>(options)) {}
namespace {
ClientOptions withAddress(const std::string& address) {
  ClientOptions o;
  o.address = address;
  return o;
}
}  // namespace

Client::Client(const std::string& address) : Client(withAddress(address)) {}
Client::Client(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::~Client() = default;
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;

bool Client::waitForConnected(std::chrono::milliseconds timeout) {
  return impl_->channel->WaitForConnected(std::chrono::system_clock::now() + timeout);
}

ServiceInfo Client::info() {
  auto ctx = impl_->context();
  v1::InfoResponse r;
  client::check(impl_->stub->Info(ctx.get(), v1::InfoRequest(), &r), "Info");
  ServiceInfo out;
  out.version = r.version();
  out.backend = r.backend();
  out.description = r.description();
  for (const auto& d : r.devices()) out.devices.push_back({d.name(), d.type(), d.driver(), d.chosen()});
  out.maxMessageBytes = r.limits().max_message_bytes();
  out.maxQueueBytes = r.limits().max_queue_bytes();
  out.maxBatchDelayUs = r.limits().max_batch_delay_us();
  out.maxRegions = r.limits().max_regions();
  out.sharedMemory = r.shared_memory();
  return out;
}

void Client::ping() {
  auto ctx = impl_->context();
  v1::EmptyResponse r;
  client::check(impl_->stub->Empty(ctx.get(), v1::EmptyRequest(), &r), "Empty");
}

// ---- asynchronous twins: the sync call on a thread of its own, on a Client sharing this one's
// channel.

namespace {

template <class F>
std::future<void> launch(std::shared_ptr<Client::Impl> impl, F f) {
  return std::async(std::launch::async, [impl = std::move(impl), f = std::move(f)]() mutable {
    f(*impl);
  });
}

}  // namespace

struct ClientAccess {
  static Client make(std::shared_ptr<Client::Impl> impl) { return Client(std::move(impl)); }
};

#define VKROT_CLIENT_ASYNC(call)                                         \
  return launch(impl_, [=](Client::Impl&) mutable {                      \
    Client c = ClientAccess::make(impl);                                 \
    c.call;                                                              \
  })

std::future<void> Client::rotateAsync(const glm::quat& q, ConstPointSpan in, PointSpan out) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(rotate(q, in, out));
}
std::future<void> Client::rotateAsync(const Rotation& r, ConstPointSpan in, PointSpan out) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(rotate(r, in, out));
}
std::future<void> Client::rotateAsync(std::span<const glm::quat> q, ConstPointSpan in,
                                      PointSpan out) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(rotate(q, in, out));
}
std::future<void> Client::slerpAsync(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                                     std::span<const float> t, std::span<glm::quat> out,
                                     SlerpPath path) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(slerp(q0, q1, t, out, path));
}
std::future<void> Client::slerpAsync(const glm::quat& q0, const glm::quat& q1,
                                     std::span<const float> t, std::span<glm::quat> out,
                                     SlerpPath path) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(slerp(q0, q1, t, out, path));
}
std::future<void> Client::composeAsync(std::span<const glm::quat> a, std::span<const glm::quat> b,
                                       std::span<glm::quat> out) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(compose(a, b, out));
}
std::future<void> Client::transformAsync(const Pose& pose, ConstPointSpan in, PointSpan out,
                                         std::optional<glm::dvec3> center) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(transform(pose, in, out, center));
}
std::future<void> Client::deskewAsync(const DeskewSpec& spec, ConstPointSpan in, PointSpan out) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(deskew(spec, in, out));
}
std::future<void> Client::rotateAsync(const Rotation& r, const RegionPoints& points) {
  auto impl = impl_;
  VKROT_CLIENT_ASYNC(rotate(r, points));
}

#undef VKROT_CLIENT_ASYNC

}  // namespace vkrot
