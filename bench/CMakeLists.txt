# Quick throughput probes; not built by default and not run by ctest:
#   cmake --build build --target cpufast_probe && build/bench/cpufast_probe
add_executable(cpufast_probe EXCLUDE_FROM_ALL cpufast_probe.cpp)
target_link_libraries(cpufast_probe PRIVATE vkrot vkrot_cpufast glm::glm vkrot_warnings)
# -O3 for the probe alone, so that GCC vectorises the plain glm loops it compares against (no
# -march: the fast path dispatches by itself, and the glm loops get the x86-64 baseline).
target_compile_options(cpufast_probe PRIVATE -O3)
