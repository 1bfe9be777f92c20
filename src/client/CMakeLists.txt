# vkrot_client: vkrot::Client (src/include/vkrot/client.hpp), the C++ client of `vkrot serve`.
# The public header has no gRPC or protobuf in it; they are private to this library.
add_library(vkrot_client STATIC
  client.cpp
  calls.cpp
  cloud.cpp
  shared_region.cpp
  wire.cpp)
target_include_directories(vkrot_client PUBLIC "${PROJECT_SOURCE_DIR}/src/include")
target_link_libraries(vkrot_client PUBLIC vkrot_reference glm::glm PRIVATE vkrot_proto vkrot_warnings)
