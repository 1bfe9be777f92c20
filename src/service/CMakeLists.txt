# Provisional (branch h-transport): the service library's CMakeLists merges this include.
include("${CMAKE_CURRENT_SOURCE_DIR}/transport.cmake")
