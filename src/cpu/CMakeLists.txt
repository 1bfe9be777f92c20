# The scalar CPU reference (vkrot::ref): float and double, no Vulkan; and vkrot::Pose (double).
# Eigen (header-only, Debian libeigen3-dev) solves the reductions' small eigenproblem and SVD; it
# is needed to build vkrot only, not by its users (no Eigen type in a public header).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(vkrot_reference STATIC pose.cpp pose_arc.cpp reference.cpp reduce.cpp trajectory.cpp spline.cpp)
target_include_directories(vkrot_reference PUBLIC
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src/include>" "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(vkrot_reference PUBLIC glm::glm
  PRIVATE $<BUILD_INTERFACE:vkrot_warnings> $<BUILD_INTERFACE:Eigen3::Eigen>)
# The reference defines the formulas; keep the compiler from contracting a*b+c into FMA so the
# float results are the same on every build.
target_compile_options(vkrot_reference PRIVATE -ffp-contract=off)
