// The private side of vkrot::Client: the channel and stub, the error mapping and the proto
// conversions shared by the call files (calls.cpp, cloud.cpp, shared_region.cpp).
#pragma once

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "vkrot/client.hpp"
#include "vkrot/v1/rotation.grpc.pb.h"

namespace vkrot {

struct Client::Impl {
  ClientOptions options;
  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<v1::RotationService::Stub> stub;
  std::unique_ptr<grpc::GenericStub> generic;  // for the wire-level calls (wire.hpp)
  std::mutex limitMutex;
  std::uint64_t maxUnaryBytes = 0;  // 0: not known yet

  explicit Impl(const ClientOptions& o);
  // A context with the options' deadline.
  std::unique_ptr<grpc::ClientContext> context() const;
  // The largest unary request in bytes (options, else the server's limit, asked once).
  std::uint64_t unaryLimit();
};

namespace client {

// Throws ServiceError for a failed status of the RPC `rpc`.
void check(const grpc::Status& status, const char* rpc);
[[noreturn]] void invalid(const std::string& message);

v1::Quaternion toProto(const glm::dquat& q);
void setRotation(const Client::Rotation& r, v1::Quaternion* quaternion, v1::AxisAngle* axisAngle,
                 v1::Matrix* matrix, v1::Euler* euler);
void toProto(const Client::RigidPose& pose, v1::Pose* out);
void toProto(const Pose& pose, v1::Pose* out);
v1::PointLayout toProto(PointLayout layout);
v1::TimeEncoding toProto(TimeEncoding encoding);

}  // namespace client
}  // namespace vkrot
