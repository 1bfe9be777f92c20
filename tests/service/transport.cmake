# The service's transport (vkrot_service_transport): listen addresses, the Unix listener with a
# real grpc::Server (peer credentials, 10 000 connections), shared-memory regions, metrics over
# HTTP. No Vulkan device needed. Included by tests/service/CMakeLists.txt.
vkrot_add_test(transport_test PREFIX service.transport. LIBS vkrot_service_transport vkrot_proto
  GTest::gtest_main SOURCES "${CMAKE_CURRENT_LIST_DIR}/transport_test.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/transport_regions_test.cpp"
  "${CMAKE_CURRENT_LIST_DIR}/transport_metrics_test.cpp")
