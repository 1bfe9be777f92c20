// The work of each point and quaternion RPC on the Engine: decode (decode.hpp), one Engine
// call, encode. Throws vkrot::Error (InvalidArgument for a bad request, Vulkan for a device
// failure) or StatusError.
#pragma once

#include <optional>
#include <string>

#include "service/regions.hpp"
#include "service/unix_listener.hpp"

#include "vkrot/engine.hpp"
#include "vkrot/v1/rotation.pb.h"

namespace vkrot::service {

// A failure with its own gRPC status code (grpc::StatusCode values).
struct StatusError {
  int code;
  std::string message;
};

// What a call may reach of shared memory: the registry and its peer's credentials (a Unix-socket
// peer of the server's listener; nullopt for TCP).
struct SharedAccess {
  const RegionRegistry* regions = nullptr;
  std::optional<PeerIdentity> peer;
};

// The point calls. The request gives up its inline float32 point bytes: the result is written
// over them and moved into the response (no zero-filled buffer of the response's own).
void runRotate(Engine& engine, v1::RotateRequest& request, v1::PointsResponse* response,
               const SharedAccess& shared = {});
void runTransform(Engine& engine, v1::TransformRequest& request, v1::PointsResponse* response,
                  const SharedAccess& shared = {});
void runDeskew(Engine& engine, v1::DeskewRequest& request, v1::PointsResponse* response,
               const SharedAccess& shared = {});
// The gRPC status code of a RegionError.
int regionStatusCode(const RegionError& e);
void runSlerp(Engine& engine, const v1::SlerpRequest& request, v1::QuaternionsResponse* response);
void runCompose(Engine& engine, const v1::ComposeRequest& request, v1::QuaternionsResponse* response);

}  // namespace vkrot::service
