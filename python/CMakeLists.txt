# The Python package `vkrot` in the build tree: python/vkrot/*.py copied into
# ${PROJECT_BINARY_DIR}/python/vkrot, beside the stubs that proto/ generates there (vkrot/v1/), so
# that PYTHONPATH=<build>/python makes `import vkrot` work. The client tests (tests/python, pytest
# against a real `vkrot serve` child) are two ctest tests: python.client, python.client.vulkan.

# A python3 that has the packages the client and its tests need (python3-grpcio,
# python3-protobuf, python3-numpy, python3-pytest): the first one on PATH that imports them all,
# or -DVKROT_PYTHON=...
function(vkrot_python_usable result candidate)
  execute_process(COMMAND "${candidate}" -c "import grpc, google.protobuf, numpy, pytest"
    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    set(${result} FALSE PARENT_SCOPE)
  endif()
endfunction()
find_program(VKROT_PYTHON NAMES python3 VALIDATOR vkrot_python_usable
  DOC "python3 with grpc, protobuf, numpy and pytest (the Python client and its tests)")
if(NOT VKROT_PYTHON)
  message(FATAL_ERROR "No python3 on PATH imports grpc, google.protobuf, numpy and pytest: "
    "run scripts/install-deps.sh (python3-grpcio, python3-protobuf, python3-numpy, python3-pytest), "
    "pass -DVKROT_PYTHON=/path/to/python3, or configure with -DVKROT_SERVICE=OFF")
endif()

set(vkrot_py_sources __init__.py _encode.py _shared.py client.py)
set(vkrot_py_out "${PROJECT_BINARY_DIR}/python/vkrot")
set(vkrot_py_copies)
foreach(file IN LISTS vkrot_py_sources)
  add_custom_command(
    OUTPUT "${vkrot_py_out}/${file}"
    COMMAND "${CMAKE_COMMAND}" -E copy_if_different "${CMAKE_CURRENT_SOURCE_DIR}/vkrot/${file}"
            "${vkrot_py_out}/${file}"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/vkrot/${file}"
    COMMENT "python/vkrot/${file}")
  list(APPEND vkrot_py_copies "${vkrot_py_out}/${file}")
endforeach()
add_custom_target(vkrot_python ALL DEPENDS ${vkrot_py_copies})
add_dependencies(vkrot_python vkrot_proto_python)

if(VKROT_BUILD_TESTS)
  # Twice: the server's default backend (auto), and the Vulkan device (lavapipe on CI). No cache
  # or bytecode written into the source tree; the binary under test in VKROT_CLI.
  foreach(backend IN ITEMS auto vulkan)
    set(name python.client)
    set(env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "VKROT_CLI=$<TARGET_FILE:vkrot_cli>")
    if(NOT backend STREQUAL "auto")
      set(name python.client.${backend})
      list(APPEND env "VKROT_TEST_BACKEND=${backend}")
    endif()
    add_test(NAME ${name}
      COMMAND "${VKROT_PYTHON}" -B -m pytest -q -p no:cacheprovider "${PROJECT_SOURCE_DIR}/tests/python"
      WORKING_DIRECTORY "${PROJECT_BINARY_DIR}")
    set_tests_properties(${name} PROPERTIES TIMEOUT 300 ENVIRONMENT "${env}")
  endforeach()
endif()
