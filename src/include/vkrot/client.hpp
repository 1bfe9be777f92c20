// vkrot::Client: the C++ client of the rotation service (`vkrot serve`, proto/vkrot/v1/
// rotation.proto). The calls mirror vkrot::Engine's and give the same results as the server's
// Engine would in-process. No gRPC or protobuf in this header: the connection lives behind a
// pimpl, so a program using the client needs only vkrot_client on its link line.
//
// Points travel as packed little-endian float32 xyz / xyzw or float64 xyz (far-from-origin data:
// the server shifts by an offset chosen in double). A request larger than the unary limit
// (ClientOptions::maxUnaryBytes, by default the server's --max-message-bytes less 64 KiB, asked
// once with Info) goes through the streaming RPC in chunks of ClientOptions::chunkBytes, or —
// for slerp and compose, which have no stream — as several unary calls; the result is the same.
//
// Shared memory (Unix socket, same uid only): createRegion() makes a memfd, maps it and
// registers it with the server once; the calls taking a RegionPoints then send no point bytes
// and the server rotates the region in place.
//
// Errors: every failure is a vkrot::ServiceError (a vkrot::Error) whose message names the RPC,
// the gRPC status and the server's own message; INVALID_ARGUMENT / OUT_OF_RANGE /
// FAILED_PRECONDITION have Kind::InvalidArgument, everything else (UNAVAILABLE,
// RESOURCE_EXHAUSTED, DEADLINE_EXCEEDED, ...) Kind::Io.
//
// Threads: a Client may be used from any number of threads at once. The *Async calls run the
// call on a thread of their own and return a std::future; the arrays must outlive the future.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "vkrot/engine.hpp"
#include "vkrot/error.hpp"
#include "vkrot/pose.hpp"

namespace vkrot {

// A failed RPC: the gRPC status code (grpc::StatusCode's value) and the server's message.
class ServiceError : public Error {
 public:
  ServiceError(Kind kind, const std::string& message, int grpcCode)
      : Error(kind, message), grpcCode_(grpcCode) {}
  int grpcCode() const noexcept { return grpcCode_; }

 private:
  int grpcCode_;
};

struct ClientOptions {
  // "unix:PATH", "unix:///abs/path" or "host:port" ("127.0.0.1:50051", "[::1]:50051").
  std::string address;
  // TLS (TCP only): the PEM of the CA that signed the server's certificate; empty: plaintext.
  std::string tlsRootCertsPem;
  // Mutual TLS: this client's certificate and key (PEM), with tlsRootCertsPem.
  std::string tlsClientCertPem;
  std::string tlsClientKeyPem;
  // The name to check the server's certificate against (empty: the address's host).
  std::string tlsServerName;
  // Deadline of each call (0: none).
  std::chrono::milliseconds timeout{0};
  // Largest unary request in bytes; a larger one is streamed in chunks. 0: the server's
  // --max-message-bytes (Info, asked once) less 64 KiB.
  std::uint64_t maxUnaryBytes = 0;
  // Bytes of points per message of a streamed call (each message's other arrays follow).
  std::uint64_t chunkBytes = std::uint64_t(1) << 20;
};

// What Client::info() reports about the server.
struct ServiceInfo {
  struct Device {
    std::string name, type, driver;
    bool chosen = false;
  };
  std::string version;
  std::string backend;      // "vulkan", "cpu-fast" or "cpu"
  std::string description;  // Engine::describe() on the server
  std::vector<Device> devices;
  std::uint64_t maxMessageBytes = 0, maxQueueBytes = 0, maxBatchDelayUs = 0, maxRegions = 0;
  bool sharedMemory = false;  // whether this connection may use shared memory
};

// The layout of points in a shared-memory region.
enum class PointLayout { XyzF32, XyzwF32, XyzF64 };

// `count` points of `layout` at byte `offset` of the registered region `regionId`.
struct RegionPoints {
  std::uint64_t regionId = 0;
  std::uint64_t offset = 0;
  std::uint64_t count = 0;
  PointLayout layout = PointLayout::XyzF32;
};

// How per-point times are stored: float32 or float64 seconds, or uint32 nanoseconds.
enum class TimeEncoding { F32Seconds, F64Seconds, U32Nanoseconds };

// `count` times of `encoding` at byte `offset` of the registered region `regionId`
// (SharedRegion::times): a de-skew's times that travel by reference, like RegionPoints.
struct RegionTimes {
  std::uint64_t regionId = 0;
  std::uint64_t offset = 0;
  std::uint64_t count = 0;
  TimeEncoding encoding = TimeEncoding::F32Seconds;
};

// Per-point times of a de-skew (Client::deskew): float32 or float64 seconds, or uint32
// nanoseconds after `baseTime` seconds; inline, or in a shared region (the Unix socket only).
struct DeskewTimes {
  std::variant<std::span<const float>, std::span<const double>, std::span<const std::uint32_t>,
               RegionTimes>
      values;
  double baseTime = 0;  // for nanoseconds
};

// A de-skew: point i, captured at time s_i, gets the pose interpolated between `start` (at
// startTime) and `end` (at endTime), as Engine::transformInterpolated with
// tau_i = (s_i - startTime) / (endTime - startTime).
struct DeskewSpec {
  Pose start, end;
  double startTime = 0, endTime = 1;
  DeskewTimes times;
  bool rotateOnly = false;
};

struct ClientAccess;

class Client {
 public:
  // A rotation the way the service takes it (each is normalised / checked by the server).
  struct AxisAngle {
    glm::dvec3 axis{0.0, 0.0, 1.0};  // any non-zero length
    double angle = 0;                // radians
  };
  struct Matrix {
    std::vector<double> rowMajor;  // 9 (3x3) or 16 (4x4 with a zero translation for rotate)
  };
  struct Euler {
    std::string sequence = "zyx";  // any of the 12 sequences
    bool intrinsic = true;
    glm::dvec3 angles{0.0};  // radians
  };
  using Rotation = std::variant<glm::dquat, AxisAngle, Matrix, Euler>;

  // A rigid pose p' = R p + t with its rotation in any form (Transform, TransformCloud).
  struct RigidPose {
    Rotation rotation = glm::dquat(1.0, 0.0, 0.0, 0.0);
    glm::dvec3 translation{0.0};
  };

  // A region of shared memory (a memfd) mapped here and registered with the server; freed and
  // unregistered by the destructor. Move-only.
  class SharedRegion {
   public:
    SharedRegion(SharedRegion&&) noexcept;
    SharedRegion& operator=(SharedRegion&&) noexcept;
    ~SharedRegion();
    std::uint64_t id() const;
    std::byte* data() const;
    std::uint64_t size() const;
    // The region's bytes from `offsetBytes` as `count` elements of T (unchecked beyond the
    // region's size, which is the caller's to respect).
    template <class T>
    std::span<T> as(std::uint64_t count, std::uint64_t offsetBytes = 0) const {
      return std::span<T>(reinterpret_cast<T*>(data() + offsetBytes), count);
    }
    // `count` points of `layout` at `offsetBytes`, to name in a call.
    RegionPoints points(PointLayout layout, std::uint64_t count, std::uint64_t offsetBytes = 0) const;
    // `count` times of `encoding` at `offsetBytes`, to name in a de-skew.
    RegionTimes times(TimeEncoding encoding, std::uint64_t count, std::uint64_t offsetBytes = 0) const;

    struct State;

   private:
    friend class Client;
    explicit SharedRegion(std::unique_ptr<State> state);
    std::unique_ptr<State> state_;
  };

  // Connects lazily: the first call opens the channel. Error(InvalidArgument) for an address
  // that is neither unix:PATH nor host:port.
  explicit Client(const ClientOptions& options);
  explicit Client(const std::string& address);
  ~Client();
  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;

  // Waits up to `timeout` for the connection to be ready; false if it is not.
  bool waitForConnected(std::chrono::milliseconds timeout);
  // The server's version, backend, devices and limits.
  ServiceInfo info();
  // The Empty RPC: the cost of a call itself.
  void ping();

  // --- Rotate: by one rotation, or point i by q[i] / axisAngle[i] (x, y, z, angle in radians).
  void rotate(const glm::quat& q, ConstPointSpan in, PointSpan out);
  void rotate(const glm::quat& q, PointSpan points);
  void rotate(const Rotation& r, ConstPointSpan in, PointSpan out);
  void rotate(const Rotation& r, std::span<const glm::dvec3> in, std::span<glm::dvec3> out);
  void rotate(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
  void rotateAxisAngle(const glm::dvec3& axis, double angle, ConstPointSpan in, PointSpan out);
  void rotateAxisAngle(std::span<const glm::vec4> axisAngle, ConstPointSpan in, PointSpan out);
  // In place in a shared-memory region: no point bytes on the socket.
  void rotate(const Rotation& r, const RegionPoints& points);

  // --- Slerp: element-wise, or one arc at many t. Compose: a[i] b[i], or a[i] b.
  void slerp(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
             std::span<const float> t, std::span<glm::quat> out,
             SlerpPath path = SlerpPath::Shortest);
  void slerp(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
             std::span<glm::quat> out, SlerpPath path = SlerpPath::Shortest);
  void compose(std::span<const glm::quat> a, std::span<const glm::quat> b,
               std::span<glm::quat> out);
  void compose(std::span<const glm::quat> a, const glm::quat& b, std::span<glm::quat> out);

  // --- Transform: p' = R p + t, or about `center`: p' = R (p - c) + c + t.
  void transform(const Pose& pose, ConstPointSpan in, PointSpan out,
                 std::optional<glm::dvec3> center = {});
  void transform(const Pose& pose, std::span<const glm::dvec3> in, std::span<glm::dvec3> out,
                 std::optional<glm::dvec3> center = {});
  void transform(const Pose& pose, const RegionPoints& points, std::optional<glm::dvec3> center = {});

  // --- Deskew (see DeskewSpec); the times have one value per point.
  void deskew(const DeskewSpec& spec, ConstPointSpan in, PointSpan out);
  void deskew(const DeskewSpec& spec, std::span<const glm::dvec3> in, std::span<glm::dvec3> out);
  void deskew(const DeskewSpec& spec, const RegionPoints& points);

  // --- Asynchronous twins: the same call on a thread of its own.
  std::future<void> rotateAsync(const glm::quat& q, ConstPointSpan in, PointSpan out);
  std::future<void> rotateAsync(const Rotation& r, ConstPointSpan in, PointSpan out);
  std::future<void> rotateAsync(std::span<const glm::quat> q, ConstPointSpan in, PointSpan out);
  std::future<void> slerpAsync(std::span<const glm::quat> q0, std::span<const glm::quat> q1,
                               std::span<const float> t, std::span<glm::quat> out,
                               SlerpPath path = SlerpPath::Shortest);
  std::future<void> slerpAsync(const glm::quat& q0, const glm::quat& q1, std::span<const float> t,
                               std::span<glm::quat> out, SlerpPath path = SlerpPath::Shortest);
  std::future<void> composeAsync(std::span<const glm::quat> a, std::span<const glm::quat> b,
                                 std::span<glm::quat> out);
  std::future<void> transformAsync(const Pose& pose, ConstPointSpan in, PointSpan out,
                                   std::optional<glm::dvec3> center = {});
  std::future<void> deskewAsync(const DeskewSpec& spec, ConstPointSpan in, PointSpan out);
  std::future<void> rotateAsync(const Rotation& r, const RegionPoints& points);

  // --- Shared memory: a memfd of `bytes` bytes, mapped here, registered once.
  SharedRegion createRegion(std::uint64_t bytes);

  // --- TransformCloud: a PLY or XYZ file through the server, with `vkrot rotate`'s semantics.
  // `read` fills up to n bytes and returns how many (0 at the end); `write` gets the output's
  // bytes in order. On an error the output written so far is incomplete and must be discarded.
  struct CloudRequest {
    std::string inputFormat;   // "ply" or "xyz"; empty: detected by the server
    std::string outputFormat;  // "ply-binary", "ply-ascii", "xyz"; empty: as the input
    RigidPose pose;
    std::optional<glm::dvec3> center;
    std::string inputName;  // named in the server's error messages (e.g. the file's name)
  };
  struct CloudSummary {
    std::uint64_t points = 0, bytesIn = 0, bytesOut = 0;
  };
  CloudSummary transformCloud(const CloudRequest& request,
                              const std::function<std::size_t(char*, std::size_t)>& read,
                              const std::function<void(const char*, std::size_t)>& write);

  struct Impl;

 private:
  friend struct ClientAccess;
  explicit Client(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace vkrot
