# vkrot_service: `vkrot serve`, the gRPC rotation service on one shared vkrot::Engine (public API
# only). Linked by the vkrot tool (src/cli/serve.cpp) and the service tests.
find_package(gRPC CONFIG REQUIRED)
include("${CMAKE_CURRENT_SOURCE_DIR}/transport.cmake")

add_library(vkrot_service STATIC
  admission.cpp
  call_tracker.cpp
  cloud_call.cpp
  decode.cpp
  decode_times.cpp
  inline_calls.cpp
  log.cpp
  ops.cpp
  pending_gate.cpp
  rotation_service.cpp
  server.cpp
  service_core.cpp
  stream_calls.cpp)
target_include_directories(vkrot_service PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(vkrot_service PRIVATE VKROT_VERSION="${PROJECT_VERSION}")
find_package(absl CONFIG REQUIRED)  # absl::SetMutexDeadlockDetectionMode (server.cpp)
target_link_libraries(vkrot_service PUBLIC vkrot vkrot_proto vkrot_service_transport vkrot_pointcloud gRPC::grpc++ gRPC::grpc++_reflection
  PRIVATE vkrot_warnings absl::synchronization
  vkrot_gpu)  # gpu::Runtime (EngineAccess): the small-call batches observed for vkrot_batch_size
