# ctest's python.install: a clean `cmake --install <BUILD> --component python --prefix <PREFIX>`.
file(REMOVE_RECURSE "${PREFIX}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD}" --component python --prefix "${PREFIX}"
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install of the Python package into ${PREFIX} failed")
endif()
