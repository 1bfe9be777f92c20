find_package(GTest REQUIRED)
include(GoogleTest)
include("${PROJECT_SOURCE_DIR}/cmake/TestPch.cmake")

# Under VKROT_SANITIZE the tests' own code (here and in the subdirectories) is built with ASan
# only: UBSan checks the library and the tool, which the tests drive; leaving it out of the
# test sources makes them a quarter faster to compile (16.5 s against 12.6 s for engine_test).
if(VKROT_SANITIZE)
  add_compile_options(-fno-sanitize=undefined)
endif()

# The tests are never unity builds (CMAKE_UNITY_BUILD, scripts/test.sh): the sources of one
# test program each keep their own helpers of the same names; the sanitizer build shares one
# precompiled header among them instead (VKROT_TEST_PCH).
set(CMAKE_UNITY_BUILD OFF)

# vkrot_add_test(<name> [PREFIX <p>] LIBS <libs...> SOURCES <files...>)
# One GoogleTest binary, each of its test cases registered with ctest (names prefixed by <p>).
function(vkrot_add_test name)
  cmake_parse_arguments(arg "" "PREFIX" "LIBS;SOURCES" ${ARGN})
  add_executable(${name} ${arg_SOURCES})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${arg_LIBS} vkrot_warnings GTest::gtest GTest::gmock)
  gtest_discover_tests(${name} TEST_PREFIX "${arg_PREFIX}" DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# The CPU reference against GLM and double precision (no Vulkan).
vkrot_add_test(reference_test LIBS vkrot_reference GTest::gtest_main
  SOURCES reference_test.cpp)

# Every kernel on every backend (Vulkan, CpuFast, Cpu) against the CPU reference and the
# long-double oracle: one suite, value-parameterised by backend.
add_library(vkrot_gpu_test_support STATIC support/gpu_environment.cpp)
target_include_directories(vkrot_gpu_test_support PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(vkrot_gpu_test_support PUBLIC vkrot GTest::gtest PRIVATE vkrot_warnings)
vkrot_add_test(kernels_test LIBS vkrot_gpu_test_support vkrot_gpu
  SOURCES kernels_test.cpp kernels_quat_test.cpp)
# Its Vulkan instances again on the other device paths (tests/support/gpu_environment.hpp): the
# plain kernels where the device has tuned ones, and the staged (discrete-GPU) path, the latter
# under synchronization validation (GpuEnvironment turns it on for VKROT_TEST_STAGING: an
# ENVIRONMENT property here carries one variable only).
set(vkrot_syncval "VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT")
set(vkrot_vulkan_kernels "*/Vulkan*:KernelVariants.*")
gtest_discover_tests(kernels_test TEST_PREFIX "plain." TEST_FILTER "${vkrot_vulkan_kernels}"
  DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 ENVIRONMENT "VKROT_TEST_PLAIN_KERNELS=1")
gtest_discover_tests(kernels_test TEST_PREFIX "staged." TEST_FILTER "${vkrot_vulkan_kernels}"
  DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 ENVIRONMENT "VKROT_TEST_STAGING=1")

# The device paths (kernel variants, host import, staging, descriptor reuse, pipeline cache),
# under synchronization validation.
add_executable(paths_test paths_test.cpp)
target_link_libraries(paths_test PRIVATE vkrot_gpu_test_support vkrot_gpu vkrot_warnings GTest::gtest GTest::gmock)
gtest_discover_tests(paths_test DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 ENVIRONMENT "${vkrot_syncval}")

# The host-shader contract in the sources: each kernel's parameter struct on both sides.
vkrot_add_test(interface_test LIBS vkrot_gpu GTest::gtest_main SOURCES interface_test.cpp)
target_compile_definitions(interface_test PRIVATE VKROT_SHADERS_DIR="${PROJECT_SOURCE_DIR}/shaders")

# Small calls batched into one dispatch per kernel (multi-call kernels): each call's bits alone,
# within the device limits and the staging budget; also with the GPU kernels (which batch calls
# up to 2047 elements) and on the staged (discrete-GPU) path.
vkrot_add_test(small_calls_test LIBS vkrot_gpu_test_support vkrot_gpu SOURCES small_calls_test.cpp)
gtest_discover_tests(small_calls_test TEST_PREFIX "plain." DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 600 ENVIRONMENT "VKROT_TEST_PLAIN_KERNELS=1")
gtest_discover_tests(small_calls_test TEST_PREFIX "staged." DISCOVERY_TIMEOUT 120
  PROPERTIES TIMEOUT 600 ENVIRONMENT "VKROT_TEST_STAGING=1")

# vkrot::Pose (double, no Vulkan): matrices, Euler angles, compose/inverse, interpolation.
vkrot_add_test(pose_test LIBS vkrot_reference GTest::gtest_main SOURCES pose_test.cpp)

# The rigid-transform and de-skew kernels on the Vulkan device against the CPU backend and a
# long-double reference of the double poses, and far-from-origin data through Pose::offsetFor.
vkrot_add_test(transforms_test LIBS vkrot_gpu_test_support SOURCES transforms_test.cpp)

# The engine and Vulkan layer: device, validation, chunking, arguments, failure injection.
vkrot_add_test(engine_test LIBS vkrot_gpu_test_support vkrot_gpu SOURCES engine_test.cpp)

# Double points far from the origin through the float kernels (vkrot/double_points.hpp),
# against the long-double oracle, on the CPU backends.
vkrot_add_test(double_points_test LIBS vkrot GTest::gtest_main SOURCES double_points_test.cpp)

# The CPU fast path (no Vulkan device needed): the same bits for every thread count, element
# position and forced SIMD target, and how Backend::Auto chooses (its accuracy: kernels_test).
vkrot_add_test(cpufast_test LIBS vkrot vkrot_cpufast GTest::gtest_main SOURCES cpufast_test.cpp)

# The CPU fast path on every SIMD target compiled in and run by this CPU (AVX3, AVX2, SSE4,
# SSSE3, the x86-64 baseline), forced one at a time: every kernel against the reference and the
# oracle, and the same bits for 1, 2 and 3 threads (no Vulkan device needed; a few seconds).
vkrot_add_test(cpufast_isa_test LIBS vkrot vkrot_cpufast GTest::gtest_main SOURCES cpufast_isa_test.cpp)
# The CPU fast path's rotation spline on every SIMD target, forced one at a time: against the
# long-double spline oracle and the reference, and the same bits for any thread count (no Vulkan).
vkrot_add_test(cpufast_spline_test LIBS vkrot vkrot_cpufast GTest::gtest_main SOURCES cpufast_spline_test.cpp)

# The vkrot tool's text formats, flag values, whole-file input and row output (no Vulkan).
vkrot_add_test(text_format_test LIBS vkrot_cli_text GTest::gtest_main
  SOURCES text_format_test.cpp)

# The vkrot tool run as a program: every command on both backends, malformed input, exit codes.
vkrot_add_test(cli_test LIBS vkrot vkrot_io GTest::gtest_main SOURCES cli_test.cpp)
target_compile_definitions(cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(cli_test vkrot_cli)

# Point-cloud files (vkrot_io): PLY in all three encodings and XYZ/CSV text, streamed in chunks,
# and the all-or-nothing output file.
vkrot_add_test(io_test PREFIX io. LIBS vkrot_io GTest::gtest_main
  SOURCES io_ply_test.cpp io_xyz_test.cpp io_output_file_test.cpp)

# vkrot_pointcloud's file-to-file jobs on the CPU reference and the Vulkan device: every PLY
# encoding, byte-exact passthrough, normals, far-from-origin doubles, de-skew, chunk boundaries.
vkrot_add_test(pointcloud_test LIBS vkrot_pointcloud vkrot_gpu_test_support
  SOURCES pointcloud_test.cpp)

# Axes, quaternions and matrices from 1e-300 to 1e300 and subnormal: the reference, Pose and the
# Engine's uniforms against the long-double oracle, and the Engine on every backend.
vkrot_add_test(magnitudes_test LIBS vkrot_gpu_test_support vkrot_gpu SOURCES magnitudes_test.cpp)

# The test harness: validation messages fail the test they arrive in, whatever its fixture does,
# and a device test without the validation layer fails (probe tests run in a child process).
# The probes (DISABLED_*) are run only by those tests, in a child, so ctest does not list them.
add_executable(harness_test harness_test.cpp)
target_include_directories(harness_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(harness_test PRIVATE vkrot_gpu_test_support vkrot_warnings GTest::gtest GTest::gmock)
gtest_discover_tests(harness_test TEST_FILTER "Harness.*" DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)

# Fault injection: signals, failing file operations (an LD_PRELOAD shim) and failing Vulkan
# calls (a test-only layer); see tests/fault/.
add_subdirectory(fault)
# vkrot serve, end to end (tests/service).
if(VKROT_SERVICE)
  add_subdirectory(service)
endif()

# Many callers on one Engine: threads, async calls, batching, cancellation, several Engines on
# one shared device, device loss, the staging budget, the pipeline-cache race (eight
# cache_writer processes at once), DeviceBuffer chains, and the 16-thread stress test on
# every backend, under synchronization validation. Also the ThreadSanitizer stage's suite (scripts/test.sh).
add_executable(cache_writer cache_writer.cpp)
target_link_libraries(cache_writer PRIVATE vkrot vkrot_warnings)
add_executable(concurrency_test concurrency_test.cpp device_buffer_test.cpp)
target_link_libraries(concurrency_test PRIVATE vkrot_gpu_test_support vkrot_gpu vkrot_warnings GTest::gtest GTest::gmock)
target_compile_definitions(concurrency_test PRIVATE VKROT_CACHE_WRITER="$<TARGET_FILE:cache_writer>")
add_dependencies(concurrency_test cache_writer)
gtest_discover_tests(concurrency_test DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900 ENVIRONMENT "${vkrot_syncval}")

# Inputs that once gave wrong or lost points with no error (issue 7): XYZ first lines and line
# ends, PLY header versions and old exporters' lines, integer positions.
vkrot_add_test(io_hardening_test PREFIX io. LIBS vkrot_io GTest::gtest_main
  SOURCES io_hardening_test.cpp)

# Point-cloud jobs against layouts that once gave wrong points (issue 7): outliers, jumps and
# alternating near/far double points, --check against the exact result, per-point errors.
vkrot_add_test(pointcloud_hardening_test LIBS vkrot_pointcloud GTest::gtest_main
  SOURCES pointcloud_hardening_test.cpp)

# The job's progress callback: the last report before the commit, so a throwing callback leaves
# no output (vkrot.transform_file's Python callbacks).
vkrot_add_test(pointcloud_progress_test LIBS vkrot_pointcloud GTest::gtest_main
  SOURCES pointcloud_progress_test.cpp)

# The vkrot tool against inputs and environments that once gave a wrong exit code or a silent
# wrong result (issue 7), on the CPU backend.
vkrot_add_test(cli_hardening_test LIBS GTest::gtest_main SOURCES cli_hardening_test.cpp)
target_compile_definitions(cli_hardening_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
target_link_libraries(cli_hardening_test PRIVATE vkrot_io)
add_dependencies(cli_hardening_test vkrot_cli)

# Embedding (issue 8): an Engine on the test's own device and instance (validation layer and
# synchronization validation on, its own messenger: 0 messages after the device is destroyed),
# vkrot::Recorder into the test's command buffers: every operation against the host-array call,
# a chain with the documented barriers, chunking, two Engines on one device, and the rejected
# calls and devices.
add_executable(embed_test embed_test.cpp)
target_link_libraries(embed_test PRIVATE vkrot Vulkan::Headers vkrot_warnings GTest::gtest GTest::gmock GTest::gtest_main)
gtest_discover_tests(embed_test DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 300 ENVIRONMENT "${vkrot_syncval}")
# The batched conversions and element-wise operations (issue 11 §1) on every backend against the
# long-double oracle.
vkrot_add_test(convert_ops_test LIBS vkrot_gpu_test_support vkrot_gpu SOURCES convert_ops_test.cpp)
# `vkrot convert` run as a program.
vkrot_add_test(convert_cli_test LIBS vkrot_reference GTest::gtest_main SOURCES convert_cli_test.cpp)
target_compile_definitions(convert_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(convert_cli_test vkrot_cli)

# The reductions (mean rotation, align_vectors, Umeyama) on every backend against the long-double
# oracle (tests/support/reduce_oracle.hpp, Eigen in long double) and known answers.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
vkrot_add_test(reduce_test LIBS vkrot_gpu_test_support Eigen3::Eigen
  SOURCES reduce_mean_test.cpp reduce_align_test.cpp)
# The CPU fast path's reduction partials on every SIMD target against the same terms summed in
# double, at the accumulation bound (large dynamic range, an adversarial order), and the same bits
# for 1, 2 and 3 threads (no Vulkan device needed).
vkrot_add_test(reduce_fast_test LIBS vkrot vkrot_cpufast GTest::gtest_main SOURCES reduce_fast_test.cpp)

# Interpolation along a trajectory (keyframe slerp) on every backend against the long-double oracle.
vkrot_add_test(traj_keyframe_test LIBS vkrot_gpu_test_support SOURCES traj_keyframe_test.cpp)
# De-skew along K keyframe poses on every backend against the long-double oracle.
vkrot_add_test(traj_deskew_test LIBS vkrot_gpu_test_support SOURCES traj_deskew_test.cpp)
# The cubic rotation spline and squad on every backend against the long-double oracle and known answers.
vkrot_add_test(traj_spline_test LIBS vkrot_gpu_test_support SOURCES traj_spline_test.cpp)
# KeyframeOptions::solvedSpline: the spline solved once for many calls gives the same bits.
vkrot_add_test(traj_solved_spline_test LIBS vkrot_gpu_test_support SOURCES traj_solved_spline_test.cpp)
# `vkrot interpolate --spline / --squad` run as a program.
vkrot_add_test(traj_spline_cli_test LIBS vkrot_reference glm::glm GTest::gtest_main SOURCES traj_spline_cli_test.cpp)
target_compile_definitions(traj_spline_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(traj_spline_cli_test vkrot_cli)
# `vkrot interpolate` run as a program (TUM keyframes, exit codes).
vkrot_add_test(traj_cli_test LIBS vkrot_reference glm::glm GTest::gtest_main SOURCES traj_cli_test.cpp)
target_compile_definitions(traj_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(traj_cli_test vkrot_cli)
# `vkrot rotate --trajectory` run as a program (TUM poses, PLY and XYZ, every backend, against the
# long-double oracle; errors), and the K-pose double-point path of the library.
vkrot_add_test(traj_rotate_cli_test LIBS vkrot_reference glm::glm GTest::gtest_main SOURCES traj_rotate_cli_test.cpp)
target_compile_definitions(traj_rotate_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(traj_rotate_cli_test vkrot_cli)
vkrot_add_test(traj_double_points_test LIBS vkrot_gpu_test_support SOURCES traj_double_points_test.cpp)
# De-skew along K poses with the rotation spline (KeyframeRotation::Spline) on every backend
# against the long-double spline oracle, rotationSpline and the slerp form; the double-point path.
# `vkrot rotate --trajectory --spline` run as a program against the long-double spline oracle.
vkrot_add_test(traj_rotate_spline_cli_test LIBS vkrot_reference glm::glm GTest::gtest_main SOURCES traj_rotate_spline_cli_test.cpp)
target_compile_definitions(traj_rotate_spline_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(traj_rotate_spline_cli_test vkrot_cli)
vkrot_add_test(traj_deskew_spline_test LIBS vkrot_gpu_test_support SOURCES traj_deskew_spline_test.cpp)
# `vkrot mean` and `vkrot align` run as programs (known answers, bad input).
vkrot_add_test(reduce_cli_test LIBS vkrot_reference glm::glm GTest::gtest_main SOURCES reduce_cli_test.cpp)
target_compile_definitions(reduce_cli_test PRIVATE VKROT_CLI_PATH="$<TARGET_FILE:vkrot_cli>")
add_dependencies(reduce_cli_test vkrot_cli)

# docs/headless-ci.md: its quotes are still in the scripts, the Dockerfile and the CI example
# run only the project's scripts, and pinning the loader to lavapipe works as it says.
add_test(NAME docs.headless_ci
  COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/docs/headless_ci_test.py"
    "${PROJECT_SOURCE_DIR}" "$<TARGET_FILE:vkrot_cli>")
set_tests_properties(docs.headless_ci PROPERTIES TIMEOUT 120)

# `vkrot selftest` (issue 12 §3) as a program on lavapipe: --quick passes with a row for every
# library function, builtin and kernel; a bound tightened through --testing-bound fails and is
# named; bad flags are exit 2. selftest.reference_doc: docs/glsl-reference.md is what
# scripts/glsl-reference.py makes of the header comments and the committed selftest JSON.
foreach(mode quick violation)
  add_test(NAME selftest.${mode} COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/selftest_test.py"
    ${mode} "$<TARGET_FILE:vkrot_cli>" "${CMAKE_CURRENT_BINARY_DIR}/selftest-${mode}.json")
endforeach()
add_test(NAME selftest.usage COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/selftest_test.py"
  usage "$<TARGET_FILE:vkrot_cli>")
add_test(NAME selftest.reference_doc COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/scripts/glsl-reference.py" --check)
set_tests_properties(selftest.quick selftest.violation selftest.usage selftest.reference_doc PROPERTIES TIMEOUT 300 LABELS selftest)

# The CPU fast path's SIMD conversion loops (issue 11 §5): the reference's bits at every vector
# position, partial vector, output alignment (non-temporal stores), thread count and SIMD target;
# Euler -> quaternion against the reference and the long-double oracle.
vkrot_add_test(convert_fast_test LIBS vkrot vkrot_cpufast GTest::gtest_main SOURCES convert_fast_test.cpp)

# The shared precompiled header, where VKROT_TEST_PCH asks for it (cmake/TestPch.cmake).
vkrot_test_pch()
