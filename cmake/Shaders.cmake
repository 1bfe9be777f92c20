# vkrot_add_shader(<target> <file.comp> [SUFFIX <s> DEFINE <macro>])
# Compiles a compute shader to SPIR-V at build time (glslangValidator, Vulkan 1.1 target, with a
# depfile so that editing an included .glsl/.h rebuilds exactly the shaders that include it),
# validates it with spirv-val, and turns it into a C++ header holding
#   inline constexpr uint32_t k<Name>Spirv[] = {...};
# in ${CMAKE_CURRENT_BINARY_DIR}/spirv/<file>.spv.h. The header is added to <target>'s sources.
# SUFFIX and DEFINE: a variant of the same source compiled with -D<macro>, named <file>_<s>
# (header <file>_<s>.spv.h, symbol k<File><S>Spirv).
function(vkrot_add_shader target source)
  cmake_parse_arguments(arg "" "SUFFIX;DEFINE" "" ${ARGN})
  get_filename_component(name "${source}" NAME_WE)
  set(src "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
  set(defines "")
  if(arg_SUFFIX)
    string(APPEND name "_${arg_SUFFIX}")
    set(defines "-D${arg_DEFINE}")
    set(main "")  # a source is the MAIN_DEPENDENCY of one command only
    set(depends "${src}")
  else()
    set(main MAIN_DEPENDENCY "${src}")
    set(depends "")
  endif()
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/spirv")
  set(spv "${out_dir}/${name}.spv")
  set(hdr "${out_dir}/${name}.spv.h")
  string(REPLACE "_" ";" parts "${name}")
  set(symbol "k")
  foreach(part IN LISTS parts)
    string(SUBSTRING "${part}" 0 1 first)
    string(SUBSTRING "${part}" 1 -1 rest)
    string(TOUPPER "${first}" first)
    string(APPEND symbol "${first}${rest}")
  endforeach()
  string(APPEND symbol "Spirv")
  add_custom_command(
    OUTPUT "${spv}" "${hdr}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${out_dir}"
    COMMAND "${GLSLANG_VALIDATOR}" -V --target-env vulkan1.1 -g0 --quiet ${defines}
            --depfile "${spv}.d" -o "${spv}" "${src}"
    COMMAND "${SPIRV_VAL}" --target-env vulkan1.1 "${spv}"
    COMMAND "${CMAKE_COMMAND}" -DSPV=${spv} -DHEADER=${hdr} -DSYMBOL=${symbol}
            -P "${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake"
    ${main}
    DEPENDS "${PROJECT_SOURCE_DIR}/cmake/EmbedSpirv.cmake" ${depends}
    DEPFILE "${spv}.d"
    COMMENT "Compiling and validating ${name}"
    VERBATIM)
  target_sources(${target} PRIVATE "${hdr}")
endfunction()
