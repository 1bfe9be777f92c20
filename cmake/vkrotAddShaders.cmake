# vkrot_add_shaders(<target> SOURCES a.comp [b.comp ...] [EMBED]
#                   [DEFINES NAME[=VALUE] ...] [INCLUDE_DIRS dir ...]
#                   [TARGET_ENV vulkan1.1] [INSTALL_DESTINATION dir])
#
# Compiles compute (or any stage's) GLSL shaders of <target> to SPIR-V at build time with
# glslangValidator, -I on vkrot's GLSL include directory (the one vkrot::glsl carries), so that
#   #include "vkrot/quat.glsl"
# resolves (a quoted include: glslang looks up -I directories for those, not for <...> ones).
# A depfile makes an edit of any included file rebuild exactly the shaders that include it;
# every module is checked with spirv-val. Relative SOURCES are relative to the calling
# directory.
#   EMBED: each a.comp becomes a header a.spv.h in <build>/<target>_spirv/ holding
#            inline constexpr std::uint32_t kASpirv[] = {...};
#          (the name in UpperCamelCase: my_kernel.comp -> kMyKernelSpirv), added to <target>'s
#          sources, with that directory on its include path: #include "a.spv.h".
#   else:  the modules are <build>/<target>_spirv/a.spv, built before <target>; with
#          INSTALL_DESTINATION, `cmake --install` puts them there.
# Shipped with the vkrot package (find_package(vkrot)) and defined by add_subdirectory(vkrot).
# The embed script beside this file (a global property: the function may be called from any
# directory of the build, also from a parent project of add_subdirectory(vkrot)).
if(EXISTS "${CMAKE_CURRENT_LIST_DIR}/vkrotEmbedSpirv.cmake")
  set_property(GLOBAL PROPERTY VKROT_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/vkrotEmbedSpirv.cmake")
else()
  set_property(GLOBAL PROPERTY VKROT_EMBED_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/EmbedSpirv.cmake")  # the sources
endif()

# _vkrot_spirv_symbol(<out-var> <name>): the C++ name of a module's words, my_kernel -> kMyKernelSpirv.
function(_vkrot_spirv_symbol out name)
  string(REGEX REPLACE "[^A-Za-z0-9]+" ";" parts "${name}")
  set(symbol "k")
  foreach(part IN LISTS parts)
    string(SUBSTRING "${part}" 0 1 first)
    string(SUBSTRING "${part}" 1 -1 rest)
    string(TOUPPER "${first}" first)
    string(APPEND symbol "${first}${rest}")
  endforeach()
  set(${out} "${symbol}Spirv" PARENT_SCOPE)
endfunction()

# _vkrot_shader_command(<src> <name> <out-dir> [EMBED] [MAIN_DEPENDENCY] TARGET_ENV <env>
#                       [FLAGS <glslang flags>...] [DEPENDS <files>...] COMMENT <text>)
# The build command of one module: glslangValidator (with a depfile) to <out-dir>/<name>.spv,
# spirv-val, and with EMBED the header <out-dir>/<name>.spv.h holding k<Name>Spirv[]. Shared by
# vkrot_add_shaders and vkrot's own kernels (cmake/Shaders.cmake). MAIN_DEPENDENCY: <src> is
# the command's main dependency (a source can be that of one command only).
function(_vkrot_shader_command src name out_dir)
  cmake_parse_arguments(arg "EMBED;MAIN_DEPENDENCY" "TARGET_ENV;COMMENT" "FLAGS;DEPENDS" ${ARGN})
  get_property(embed_script GLOBAL PROPERTY VKROT_EMBED_SCRIPT)
  find_program(VKROT_GLSLANG_VALIDATOR glslangValidator REQUIRED)
  find_program(VKROT_SPIRV_VAL spirv-val REQUIRED)
  set(spv "${out_dir}/${name}.spv")
  set(outputs "${spv}")
  set(embed "")
  if(arg_EMBED)
    _vkrot_spirv_symbol(symbol "${name}")
    set(hdr "${out_dir}/${name}.spv.h")
    list(APPEND outputs "${hdr}")
    set(embed COMMAND "${CMAKE_COMMAND}" -DSPV=${spv} -DHEADER=${hdr} -DSYMBOL=${symbol}
                      -P "${embed_script}")
  endif()
  set(main "")
  set(depends ${arg_DEPENDS})
  if(arg_MAIN_DEPENDENCY)
    set(main MAIN_DEPENDENCY "${src}")
  else()
    list(APPEND depends "${src}")
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${out_dir}"
    COMMAND "${VKROT_GLSLANG_VALIDATOR}" -V --target-env ${arg_TARGET_ENV} --quiet ${arg_FLAGS}
            --depfile "${spv}.d" -o "${spv}" "${src}"
    COMMAND "${VKROT_SPIRV_VAL}" --target-env ${arg_TARGET_ENV} "${spv}"
    ${embed}
    ${main}
    DEPENDS "${embed_script}" ${depends}
    DEPFILE "${spv}.d"
    COMMENT "${arg_COMMENT}"
    COMMAND_EXPAND_LISTS
    VERBATIM)
endfunction()

function(vkrot_add_shaders target)
  cmake_parse_arguments(arg "EMBED" "TARGET_ENV;INSTALL_DESTINATION" "SOURCES;DEFINES;INCLUDE_DIRS" ${ARGN})
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "vkrot_add_shaders(${target}): unknown arguments: ${arg_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT arg_SOURCES)
    message(FATAL_ERROR "vkrot_add_shaders(${target}): no SOURCES given")
  endif()
  if(NOT TARGET ${target})
    message(FATAL_ERROR "vkrot_add_shaders(${target}): no such target; call it after add_executable/add_library")
  endif()
  if(arg_EMBED AND arg_INSTALL_DESTINATION)
    message(FATAL_ERROR "vkrot_add_shaders(${target}): EMBED and INSTALL_DESTINATION exclude each other")
  endif()
  if(NOT arg_TARGET_ENV)
    set(arg_TARGET_ENV vulkan1.1)
  endif()
  set(glsl vkrot::glsl)
  get_target_property(aliased vkrot::glsl ALIASED_TARGET)
  if(aliased)
    set(glsl ${aliased})
  endif()
  set(includes "-I$<JOIN:$<TARGET_PROPERTY:${glsl},INTERFACE_INCLUDE_DIRECTORIES>,$<SEMICOLON>-I>")
  foreach(dir IN LISTS arg_INCLUDE_DIRS)
    get_filename_component(dir "${dir}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND includes "-I${dir}")
  endforeach()
  set(defines "")
  foreach(d IN LISTS arg_DEFINES)
    list(APPEND defines "-D${d}")
  endforeach()

  set(out_dir "${CMAKE_CURRENT_BINARY_DIR}/${target}_spirv")
  set(modules "")
  foreach(source IN LISTS arg_SOURCES)
    get_filename_component(src "${source}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    get_filename_component(name "${src}" NAME_WE)
    set(spv "${out_dir}/${name}.spv")
    set(embed "")
    if(arg_EMBED)
      set(embed EMBED)
      set(hdr "${out_dir}/${name}.spv.h")
    endif()
    _vkrot_shader_command("${src}" "${name}" "${out_dir}" ${embed} TARGET_ENV ${arg_TARGET_ENV}
      FLAGS ${includes} ${defines} MAIN_DEPENDENCY COMMENT "Compiling and validating ${name} (${target})")
    if(arg_EMBED)
      target_sources(${target} PRIVATE "${hdr}")
    else()
      list(APPEND modules "${spv}")
    endif()
  endforeach()
  if(arg_EMBED)
    target_include_directories(${target} PRIVATE "${out_dir}")
  else()
    add_custom_target(${target}_spirv ALL DEPENDS ${modules})
    add_dependencies(${target} ${target}_spirv)
    if(arg_INSTALL_DESTINATION)
      install(FILES ${modules} DESTINATION "${arg_INSTALL_DESTINATION}")
    endif()
  endif()
endfunction()
