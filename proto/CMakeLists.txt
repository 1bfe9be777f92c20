# The service protocol (vkrot/v1/rotation.proto), compiled at build time: C++ messages and gRPC
# stubs into vkrot_proto (used by src/service and src/client), Python messages and stubs into
# the build tree's Python package, ${PROJECT_BINARY_DIR}/python/vkrot/v1 (python/ is copied there).

find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(proto_src "${CMAKE_CURRENT_SOURCE_DIR}/vkrot/v1/rotation.proto")
set(cpp_out "${CMAKE_CURRENT_BINARY_DIR}/gen")
set(cpp_files
  "${cpp_out}/vkrot/v1/rotation.pb.cc" "${cpp_out}/vkrot/v1/rotation.pb.h"
  "${cpp_out}/vkrot/v1/rotation.grpc.pb.cc" "${cpp_out}/vkrot/v1/rotation.grpc.pb.h")
add_custom_command(
  OUTPUT ${cpp_files}
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${cpp_out}"
  COMMAND protobuf::protoc -I "${CMAKE_CURRENT_SOURCE_DIR}" --cpp_out "${cpp_out}"
          --grpc_out "${cpp_out}" --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN} "${proto_src}"
  DEPENDS "${proto_src}"
  COMMENT "protoc: vkrot/v1/rotation.proto (C++)")

add_library(vkrot_proto STATIC ${cpp_files})
# Generated code: its own warnings are not ours to fix.
target_include_directories(vkrot_proto SYSTEM PUBLIC "${cpp_out}")
target_link_libraries(vkrot_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
set_target_properties(vkrot_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Into the build tree's Python package (python/ is copied beside it): vkrot/v1/rotation_pb2*.py.
set(py_out "${PROJECT_BINARY_DIR}/python")
add_custom_command(
  OUTPUT "${py_out}/vkrot/v1/rotation_pb2.py" "${py_out}/vkrot/v1/rotation_pb2_grpc.py"
  COMMAND "${CMAKE_COMMAND}" -E make_directory "${py_out}"
  COMMAND protobuf::protoc -I "${CMAKE_CURRENT_SOURCE_DIR}" --python_out "${py_out}"
          --grpc_out "${py_out}" --plugin=protoc-gen-grpc=${GRPC_PYTHON_PLUGIN} "${proto_src}"
  DEPENDS "${proto_src}"
  COMMENT "protoc: vkrot/v1/rotation.proto (Python)")
add_custom_target(vkrot_proto_python ALL
  DEPENDS "${py_out}/vkrot/v1/rotation_pb2.py" "${py_out}/vkrot/v1/rotation_pb2_grpc.py")
