# Small programs that use vkrot the way an application does; each is built and, with the tests,
# run by ctest.
add_subdirectory(embed)

# examples/consumer: a separate project built against vkrot as a downstream project finds it
# (scripts/consumer-test.sh): an install prefix, add_subdirectory (shared), FetchContent, and,
# with VKROT_TEST_DEB (root only: it runs dpkg -i and dpkg -r), the .deb.
option(VKROT_TEST_DEB "Test the .deb: dpkg -i, the consumer against /usr, dpkg -r (root; changes the system)" OFF)
if(VKROT_BUILD_TESTS AND VKROT_INSTALL AND VKROT_BUILD_CLI AND NOT VKROT_SANITIZE)
  set(consumer_test "${PROJECT_SOURCE_DIR}/scripts/consumer-test.sh")
  foreach(mode install subdirectory fetchcontent)
    add_test(NAME consumer.${mode} COMMAND "${consumer_test}" ${mode} "${PROJECT_BINARY_DIR}"
      "${CMAKE_CURRENT_BINARY_DIR}/consumer-${mode}")
  endforeach()
  set_tests_properties(consumer.install consumer.fetchcontent PROPERTIES TIMEOUT 300 LABELS consumer)
  # Compiles the library from the sources again (shared): minutes on 2 cores.
  set_tests_properties(consumer.subdirectory PROPERTIES TIMEOUT 1200 LABELS consumer)
  # The longest tests of the suite (consumer.subdirectory about 2 minutes on 2 cores, the .deb
  # one 1): a high COST makes ctest start them first, beside the others, instead of last, alone.
  set_tests_properties(consumer.install consumer.subdirectory PROPERTIES COST 1000)
  if(VKROT_TEST_DEB)
    add_test(NAME consumer.deb COMMAND "${consumer_test}" deb "${PROJECT_BINARY_DIR}"
      "${CMAKE_CURRENT_BINARY_DIR}/consumer-deb")
    set_tests_properties(consumer.deb PROPERTIES TIMEOUT 600 LABELS consumer RESOURCE_LOCK dpkg COST 1000)
  endif()
endif()
