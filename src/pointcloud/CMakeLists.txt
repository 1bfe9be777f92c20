# vkrot_pointcloud: file-to-file jobs (read a point cloud, transform it with an Engine, write it),
# streamed in chunks by a reader thread, the engine's thread and a writer thread. Knows vkrot_io
# and the Engine's public API; no Vulkan handle.
find_package(Threads REQUIRED)
add_library(vkrot_pointcloud STATIC
  chunk_transform.cpp
  job.cpp
  trajectory_transform.cpp)
target_include_directories(vkrot_pointcloud PUBLIC "${PROJECT_SOURCE_DIR}/src")
target_link_libraries(vkrot_pointcloud PUBLIC vkrot vkrot_io Threads::Threads PRIVATE vkrot_warnings)
