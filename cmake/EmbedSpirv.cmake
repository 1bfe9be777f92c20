# cmake -DSPV=<in.spv> -DHEADER=<out.h> -DSYMBOL=<name> -P EmbedSpirv.cmake
# Writes the SPIR-V words of <in.spv> as a C++ array of uint32_t (host byte order is little
# endian on every platform vkrot builds for; SPIR-V's magic number checks it at load time).
file(READ "${SPV}" hex HEX)
string(LENGTH "${hex}" len)
math(EXPR rem "${len} % 8")
if(len EQUAL 0 OR NOT rem EQUAL 0)
  message(FATAL_ERROR "${SPV}: not a SPIR-V module (size is not a multiple of 4 bytes)")
endif()
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," words "${hex}")
string(REGEX REPLACE "(([^,]*,){8})" "\\1\n  " words "${words}")
file(WRITE "${HEADER}.tmp"
  "// Generated from ${SPV} by cmake/EmbedSpirv.cmake. Do not edit.\n"
  "#pragma once\n#include <cstdint>\n"
  "inline constexpr std::uint32_t ${SYMBOL}[] = {\n  ${words}\n};\n")
file(RENAME "${HEADER}.tmp" "${HEADER}")
