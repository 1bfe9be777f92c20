# What `cmake --install` puts under the prefix, and the .deb (cpack -G DEB) made of it:
#   bin/vkrot                                 the CLI (component "cli")
#   lib/libvkrot.a (or libvkrot.so.<version>) the library; the static one with the internal
#                                             libraries it needs (libvkrot_gpu.a, ...)
#   include/vkrot/*.hpp                       the public headers (not client.hpp: the service's client
#                                             library is not installed)
#   share/vkrot/glsl/vkrot/*.glsl             the GLSL library (vkrot::glsl)
#   lib/cmake/vkrot/                          vkrotConfig.cmake, vkrotConfigVersion.cmake
#                                             (SameMajorVersion), vkrotTargets.cmake,
#                                             vkrotAddShaders.cmake (+ its embed script)
#   lib/pkgconfig/vkrot.pc                    pkg-config
#   share/man/man1/vkrot.1                    the man page, made from the CLI's --help texts
#   the Python package (component "python", python/CMakeLists.txt) when VKROT_PYTHON
include(CMakePackageConfigHelpers)

set(VKROT_GLSL_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/vkrot/glsl")
set(VKROT_CMAKE_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/vkrot")

# --- the library and its headers
set(vkrot_export_targets vkrot vkrot_glsl)
if(NOT BUILD_SHARED_LIBS)
  # A static libvkrot.a needs its internal libraries at the consumer's link.
  list(APPEND vkrot_export_targets vkrot_reference vkrot_gpu vkrot_cpufast)
endif()
install(TARGETS ${vkrot_export_targets} EXPORT vkrotTargets
  ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT dev
  LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT lib NAMELINK_COMPONENT dev
  INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
file(GLOB vkrot_public_headers "${PROJECT_SOURCE_DIR}/src/include/vkrot/*.hpp")
# vkrot/client.hpp goes with the service's client library, which is not installed yet.
list(FILTER vkrot_public_headers EXCLUDE REGEX "/client\\.hpp$")
install(FILES ${vkrot_public_headers} DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/vkrot" COMPONENT dev)
list(TRANSFORM VKROT_GLSL_LIBRARY PREPEND "${PROJECT_SOURCE_DIR}/shaders/" OUTPUT_VARIABLE vkrot_glsl_files)
install(FILES ${vkrot_glsl_files} DESTINATION "${VKROT_GLSL_INSTALL_DIR}/vkrot" COMPONENT dev)

# --- the CMake package
install(EXPORT vkrotTargets NAMESPACE vkrot:: DESTINATION "${VKROT_CMAKE_INSTALL_DIR}" COMPONENT dev)
if(BUILD_SHARED_LIBS)
  set(VKROT_CONFIG_SHARED ON)
else()
  set(VKROT_CONFIG_SHARED OFF)
endif()
configure_package_config_file(cmake/vkrotConfig.cmake.in "${PROJECT_BINARY_DIR}/vkrotConfig.cmake"
  INSTALL_DESTINATION "${VKROT_CMAKE_INSTALL_DIR}" PATH_VARS VKROT_GLSL_INSTALL_DIR)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/vkrotConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/vkrotConfig.cmake" "${PROJECT_BINARY_DIR}/vkrotConfigVersion.cmake"
  cmake/vkrotAddShaders.cmake DESTINATION "${VKROT_CMAKE_INSTALL_DIR}" COMPONENT dev)
install(FILES cmake/EmbedSpirv.cmake DESTINATION "${VKROT_CMAKE_INSTALL_DIR}"
  RENAME vkrotEmbedSpirv.cmake COMPONENT dev)

# --- pkg-config
if(BUILD_SHARED_LIBS)
  set(VKROT_PC_REQUIRES "glm vulkan")
  set(VKROT_PC_LIBS "-lvkrot")
else()
  set(VKROT_PC_REQUIRES "glm vulkan libhwy")
  set(VKROT_PC_LIBS "-lvkrot -lvkrot_gpu -lvkrot_cpufast -lvkrot_reference -lpthread -ldl")
endif()
# <prefix>/<libdir>/pkgconfig back up to <prefix>: one ".." per component of libdir, plus one.
string(REGEX REPLACE "[^/]+" ".." VKROT_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/vkrot.pc.in "${PROJECT_BINARY_DIR}/vkrot.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/vkrot.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig" COMPONENT dev)

# --- the CLI and its man page
if(VKROT_BUILD_CLI)
  install(TARGETS vkrot_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT cli)
  add_custom_command(OUTPUT "${PROJECT_BINARY_DIR}/vkrot.1"
    COMMAND "${CMAKE_COMMAND}" -DVKROT=$<TARGET_FILE:vkrot_cli> -DOUT=${PROJECT_BINARY_DIR}/vkrot.1
            -DVERSION=${PROJECT_VERSION} -P "${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake"
    DEPENDS vkrot_cli "${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake"
    COMMENT "Writing the man page vkrot.1 from the CLI's --help"
    VERBATIM)
  add_custom_target(vkrot_man ALL DEPENDS "${PROJECT_BINARY_DIR}/vkrot.1")
  install(FILES "${PROJECT_BINARY_DIR}/vkrot.1" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" COMPONENT cli)
endif()

# --- the Debian package: cpack -G DEB in the build directory (scripts/package.sh)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vkrot)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "vkrot")
set(CPACK_PACKAGE_CONTACT "vkrot developers <vkrot@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "Rotate point and quaternion buffers with Vulkan compute shaders (CLI, C++ library, GLSL library)")
set(CPACK_PACKAGE_DESCRIPTION
  "vkrot rotates large buffers of points and quaternions (quaternion sandwich, Rodrigues, slerp, "
  "rigid transforms, LiDAR de-skew) with Vulkan compute shaders, a SIMD CPU path or a scalar "
  "reference, within stated error bounds. The package has the vkrot command-line tool, the C++ "
  "library with its CMake package and pkg-config file, and the GLSL quaternion library.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # vkrot_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_STRIP_FILES ON)              # the executables and shared objects (not the .a files)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # Depends from the binaries' shared libraries
# Beside what dpkg-shlibdeps finds: the Vulkan loader and a driver (loaded at run time, so not a
# link dependency), and what the headers, vkrotConfig.cmake and vkrot_add_shaders need.
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "libvulkan1, mesa-vulkan-drivers | vulkan-icd, libglm-dev, libvulkan-dev, libhwy-dev, glslang-tools, spirv-tools")
# The Python package's (python/CMakeLists.txt): what dpkg-shlibdeps cannot see in .py files; the
# client's gRPC and vkrot.dask's Dask are suggested only.
get_property(vkrot_deb_depends GLOBAL PROPERTY VKROT_DEB_DEPENDS)
foreach(dep IN LISTS vkrot_deb_depends)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", ${dep}")
endforeach()
get_property(vkrot_deb_suggests GLOBAL PROPERTY VKROT_DEB_SUGGESTS)
list(JOIN vkrot_deb_suggests ", " CPACK_DEBIAN_PACKAGE_SUGGESTS)
set(CPACK_DEB_COMPONENT_INSTALL OFF)
include(CPack)
