# A project of its own that uses vkrot the way a downstream project does: the C++ library
# (vkrot::vkrot) and the GLSL library (vkrot::glsl) in a compute shader of its own, compiled with
# vkrot_add_shaders. It finds vkrot in one of three ways (VKROT_CONSUMER_MODE):
#   package       find_package(vkrot REQUIRED): an install prefix (CMAKE_PREFIX_PATH) or /usr
#   subdirectory  add_subdirectory(<VKROT_SOURCE_DIR>)
#   fetchcontent  FetchContent from the local path <VKROT_SOURCE_DIR>
# scripts/consumer-test.sh builds and runs it in each way (and against the .deb).
cmake_minimum_required(VERSION 3.25)
project(vkrot_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(VKROT_CONSUMER_MODE package CACHE STRING "How to find vkrot: package, subdirectory or fetchcontent")
set(VKROT_REQUIRED_VERSION 0.1 CACHE STRING "package: the version find_package asks for")
if(VKROT_CONSUMER_MODE STREQUAL "package")
  find_package(vkrot ${VKROT_REQUIRED_VERSION} REQUIRED)
  message(STATUS "vkrot ${vkrot_VERSION} from ${vkrot_DIR}")
elseif(VKROT_CONSUMER_MODE STREQUAL "subdirectory")
  add_subdirectory("${VKROT_SOURCE_DIR}" vkrot)
elseif(VKROT_CONSUMER_MODE STREQUAL "fetchcontent")
  include(FetchContent)
  FetchContent_Declare(vkrot SOURCE_DIR "${VKROT_SOURCE_DIR}")
  FetchContent_MakeAvailable(vkrot)
else()
  message(FATAL_ERROR "VKROT_CONSUMER_MODE is '${VKROT_CONSUMER_MODE}': package, subdirectory or fetchcontent")
endif()
# vkrot as a part of this project brings no test, bench or example target of its own.
foreach(t vkrot_tests vkrot_bench vkrot_embed_example vk_probe vkrot_cli)
  if(TARGET ${t})
    message(FATAL_ERROR "vkrot leaked its target ${t} into the consuming project")
  endif()
endforeach()

find_package(Vulkan REQUIRED)
add_executable(vkrot_consumer main.cpp)
target_link_libraries(vkrot_consumer PRIVATE vkrot::vkrot Vulkan::Headers)
# rotate_and_slerp.comp includes "vkrot/quat.glsl"; embedded as kRotateAndSlerpSpirv.
vkrot_add_shaders(vkrot_consumer SOURCES rotate_and_slerp.comp EMBED)
