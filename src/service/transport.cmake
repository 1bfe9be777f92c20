# vkrot_service_transport: how `vkrot serve` is reached and watched: listen addresses, the Unix
# socket's own accept loop (peer credentials), shared-memory regions and Prometheus metrics.
# Included by src/service/CMakeLists.txt.
find_package(gRPC CONFIG REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(Threads REQUIRED)

add_library(vkrot_service_transport STATIC
  "${CMAKE_CURRENT_LIST_DIR}/listen_address.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/unix_listener.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/regions.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/metrics.cpp")
target_include_directories(vkrot_service_transport PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(vkrot_service_transport
  PUBLIC vkrot gRPC::grpc++ Threads::Threads
  PRIVATE prometheus-cpp::pull prometheus-cpp::core vkrot_warnings)
