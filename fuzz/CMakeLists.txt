# libFuzzer targets for the file readers (VKROT_FUZZ=ON, clang++ only): each feeds its input
# through reader -> writer and checks that what was written reads back to the same values.
# scripts/fuzz.sh configures a build-fuzz/ tree and runs them.
foreach(target ply_reader_fuzz xyz_reader_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE vkrot_io vkrot_warnings)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
