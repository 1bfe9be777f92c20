# Small programs that use vkrot the way an application does; each is built and, with the tests,
# run by ctest.
add_subdirectory(embed)
