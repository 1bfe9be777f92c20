# vkrot_add_shader(<target> <file.comp> [SUFFIX <s> DEFINE <macro>])
# (vkrot's own kernels; the command is vkrot_add_shaders' own, cmake/vkrotAddShaders.cmake)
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
  else()
    set(main MAIN_DEPENDENCY)
  endif()
  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/spirv")
  _vkrot_shader_command("${src}" "${name}" "${out_dir}" EMBED ${main} TARGET_ENV vulkan1.1
    FLAGS -g0 ${defines} COMMENT "Compiling and validating ${name}")
  set(hdr "${out_dir}/${name}.spv.h")
  target_sources(${target} PRIVATE "${hdr}")
endfunction()
