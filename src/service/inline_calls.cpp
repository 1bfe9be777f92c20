// The RPCs that run inline on the gRPC thread (no engine work): Info, and the shared-memory
// regions' RegisterRegion / UnregisterRegion (Unix-socket peers only, RegionRegistry).
#include <unistd.h>

#include "rotation_service.hpp"
#include "vkrot/error.hpp"

#ifndef VKROT_VERSION
#define VKROT_VERSION "unknown"
#endif

namespace vkrot::service {

grpc::ServerUnaryReactor* RotationServiceImpl::Info(grpc::CallbackServerContext* ctx,
                                                    const v1::InfoRequest*,
                                                    v1::InfoResponse* response) {
  const std::shared_ptr<Engine> engine = core_.engine();
  const ServeOptions& o = core_.options();
  response->set_version(VKROT_VERSION);
  response->set_backend(toString(engine->backend()));
  response->set_description(engine->describe());
  const DeviceInfo* chosen = engine->device();
  try {
    for (const DeviceInfo& d : listDevices(o.device)) {
      v1::DeviceInfo* out = response->add_devices();
      out->set_name(d.name);
      out->set_type(d.type);
      out->set_driver(d.driver);
      out->set_chosen(chosen != nullptr && chosen->index == d.index);
    }
  } catch (const Error&) {
    // No Vulkan driver: no devices to list.
  }
  v1::Limits* limits = response->mutable_limits();
  limits->set_max_message_bytes(o.maxMessageBytes);
  limits->set_max_queue_bytes(o.maxQueueBytes);
  limits->set_max_batch_delay_us(o.maxBatchDelayUs);
  limits->set_max_regions(o.maxRegions);
  const SharedAccess access = core_.accessOf(ctx->peer());
  response->set_shared_memory(access.peer.has_value() && access.peer->uid == ::getuid());
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(grpc::Status::OK);
  return reactor;
}

grpc::ServerUnaryReactor* RotationServiceImpl::RegisterRegion(grpc::CallbackServerContext* ctx,
                                                              const v1::RegisterRegionRequest* request,
                                                              v1::RegisterRegionResponse* response) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  const SharedAccess access = core_.accessOf(ctx->peer());
  grpc::Status status;
  if (!access.peer) {
    status = grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                          "shared memory is only for clients on the server's Unix socket");
  } else {
    try {
      switch (request->source_case()) {
        case v1::RegisterRegionRequest::kShmPath:
          response->set_region_id(core_.regions().registerShmPath(request->shm_path(), request->size(), *access.peer));
          break;
        case v1::RegisterRegionRequest::kMemfd:
          response->set_region_id(core_.regions().registerMemfd(request->memfd(), request->size(), *access.peer));
          break;
        default:
          status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "source: none set (shm_path or memfd)");
      }
    } catch (const RegionError& e) {
      status = grpc::Status(static_cast<grpc::StatusCode>(regionStatusCode(e)), e.what());
    } catch (const Error& e) {
      status = grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, e.what());
    }
  }
  core_.finished("RegisterRegion", status.error_code(), -1, -1);
  reactor->Finish(status);
  return reactor;
}

grpc::ServerUnaryReactor* RotationServiceImpl::UnregisterRegion(grpc::CallbackServerContext* ctx,
                                                                const v1::UnregisterRegionRequest* request,
                                                                v1::UnregisterRegionResponse*) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  const SharedAccess access = core_.accessOf(ctx->peer());
  grpc::Status status;
  if (!access.peer) {
    status = grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                          "shared memory is only for clients on the server's Unix socket");
  } else {
    try {
      core_.regions().unregister(request->region_id(), *access.peer);
    } catch (const RegionError& e) {
      status = grpc::Status(static_cast<grpc::StatusCode>(regionStatusCode(e)), e.what());
    }
  }
  core_.finished("UnregisterRegion", status.error_code(), -1, -1);
  reactor->Finish(status);
  return reactor;
}

}  // namespace vkrot::service
