# The vkrot command-line tool. Text formats, flag values and file input live in a small library the
# tests link; the commands and main() only in the executable. The CLI sees vkrot/engine.hpp and
# vkrot/reference.hpp, never a Vulkan handle.
find_package(CLI11 CONFIG REQUIRED)

add_library(vkrot_cli_text STATIC
  flags.cpp
  io.cpp
  text_format.cpp
  tum.cpp)
target_include_directories(vkrot_cli_text PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
# vkrot_io for io::OutputFile, the all-or-nothing output shared with vkrot_pointcloud.
target_link_libraries(vkrot_cli_text PUBLIC vkrot_reference vkrot_io glm::glm PRIVATE vkrot_warnings)

add_executable(vkrot_cli
  check.cpp
  report.cpp
  commands.cpp
  rotate_trajectory.cpp
  convert_command.cpp
  mean_command.cpp align_command.cpp
  interpolate_command.cpp
  selftest_command.cpp
  main.cpp)
set_target_properties(vkrot_cli PROPERTIES
  OUTPUT_NAME vkrot
  RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
target_compile_definitions(vkrot_cli PRIVATE VKROT_VERSION="${PROJECT_VERSION}")
target_link_libraries(vkrot_cli PRIVATE vkrot_cli_text vkrot vkrot_pointcloud vkrot_selftest CLI11::CLI11 vkrot_warnings)

# `vkrot serve` (src/service) when the service is built.
if(VKROT_SERVICE)
  target_sources(vkrot_cli PRIVATE serve.cpp)
  target_compile_definitions(vkrot_cli PRIVATE VKROT_HAVE_SERVICE=1)
  target_link_libraries(vkrot_cli PRIVATE vkrot_service)
endif()
target_sources(vkrot_cli PRIVATE remote.cpp)
if(VKROT_SERVICE)
  # --remote on rotate and slerp, and the loadgen command, through vkrot::Client.
  target_sources(vkrot_cli PRIVATE loadgen.cpp loadgen_bench.cpp loadgen_rss.cpp)
  target_link_libraries(vkrot_cli PRIVATE vkrot_client)
endif()
