# vkrot_io: streaming readers and writers for point-cloud files (PLY in all three encodings,
# XYZ/CSV text). Knows nothing of Vulkan or the engine.
#
# Why hand-written: Debian 12 packages no stand-alone PLY library (no rply, tinyply, miniply or
# happly); the PLY readers inside libpcl-dev and libopen3d-dev load the whole cloud into their own
# point types, need a seekable file, and do not pass untouched properties through byte for byte.
add_library(vkrot_io STATIC
  byte_stream.cpp
  chunk.cpp
  counting_source.cpp
  format_writer.cpp
  input_buffer.cpp
  number_text.cpp
  output_file.cpp
  ply_header.cpp
  ply_reader.cpp
  ply_writer.cpp
  point_stream.cpp
  scalar_type.cpp
  signal_cleanup.cpp
  temp_file.cpp
  text_util.cpp
  xyz.cpp
  xyz_to_ply.cpp)
target_include_directories(vkrot_io PUBLIC "${PROJECT_SOURCE_DIR}/src" "${PROJECT_SOURCE_DIR}/src/include")
target_link_libraries(vkrot_io PUBLIC glm::glm PRIVATE vkrot_warnings)

# Throughput on a large binary PLY (not built by default): cmake --build build --target vkrot_io_throughput
add_executable(vkrot_io_throughput EXCLUDE_FROM_ALL io_throughput.cpp)
target_link_libraries(vkrot_io_throughput PRIVATE vkrot_io vkrot_warnings)
