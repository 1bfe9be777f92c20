# cmake -DVKROT=<path to vkrot> -DOUT=<vkrot.1> -DVERSION=<x.y.z> -P ManPage.cmake
# Writes the man page from the CLI's own help: `vkrot --help` for the synopsis, the notes and the
# exit codes, then `vkrot COMMAND --help` for every subcommand it lists, so the page says what
# the installed binary does and cannot go stale.
function(run_help out)
  execute_process(COMMAND "${VKROT}" ${ARGN} --help OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${VKROT} ${ARGN} --help failed (${rc})")
  endif()
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# roff: backslashes doubled, lines that start with . or ' protected, kept verbatim (.nf).
function(to_roff out text)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  string(REGEX REPLACE "(^|\n)-" "\\1\\\\-" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

run_help(top)
# The subcommands: the lines after "Subcommands:" up to the first blank line.
string(REGEX MATCH "Subcommands:\n([^\n]+\n)+" block "${top}")
string(REGEX MATCHALL "\n  [a-z][a-z0-9-]*" names "${block}")
set(commands "")
foreach(n IN LISTS names)
  string(STRIP "${n}" n)
  list(APPEND commands "${n}")
endforeach()
if(NOT commands)
  message(FATAL_ERROR "no subcommands found in `vkrot --help`")
endif()
string(TIMESTAMP date "%Y-%m-%d" UTC)  # SOURCE_DATE_EPOCH when set (reproducible builds)
to_roff(top_roff "${top}")
string(CONCAT page ".TH VKROT 1 \"${date}\" \"vkrot ${VERSION}\" \"User Commands\"\n"
         ".SH NAME\nvkrot \\- rotate 3-D points and interpolate quaternions with Vulkan compute shaders\n"
         ".SH SYNOPSIS\n.B vkrot\n.I COMMAND\n[\\fIOPTIONS\\fR]\n"
         ".SH DESCRIPTION\n.nf\n${top_roff}\n.fi\n.SH COMMANDS\n")
foreach(c IN LISTS commands)
  run_help(help ${c})
  to_roff(help_roff "${help}")
  string(APPEND page ".SS vkrot ${c}\n.nf\n${help_roff}\n.fi\n")
endforeach()
string(APPEND page ".SH SEE ALSO\nThe README and BENCHMARKS.md of the vkrot sources; "
                   "the CMake package: find_package(vkrot); pkg-config vkrot.\n")
file(WRITE "${OUT}.tmp" "${page}")
file(RENAME "${OUT}.tmp" "${OUT}")
