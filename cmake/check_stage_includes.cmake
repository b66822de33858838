# The include rule of the stage graph (docs/architecture.md, "Build targets"): a file of stage S
# (src/S/*.cpp, src/S/*.hpp, include/pose6d/S/*.hpp) includes "pose6d/T/..." only for T = S or a
# stage T among S's declared dependencies. Run by the build before stage S compiles
# (cmake/pose6d_stage.cmake), and by tests/stage_rules on a fixture tree:
#
#   cmake -DROOT=<tree with src/ and include/> -DSTAGE=<S> -DDEPENDS=<T1,T2,...> -P check_stage_includes.cmake
#
# Prints one line per violating include, "<file>:<line>: ..." naming the rule, and fails.
# Textual on purpose: a header-only use of a later stage (an inline function, a type) has no
# symbol for a linker to miss, and a textual rule costs milliseconds.
cmake_minimum_required(VERSION 3.20)

foreach(required ROOT STAGE)
  if(NOT DEFINED ${required} OR "${${required}}" STREQUAL "")
    message(FATAL_ERROR "check_stage_includes.cmake: -D${required}=... is required")
  endif()
endforeach()
string(REPLACE "," ";" allowed "${DEPENDS}")
list(APPEND allowed "${STAGE}")
if(DEPENDS STREQUAL "")
  set(declared "none")
else()
  string(REPLACE "," ", " declared "${DEPENDS}")
endif()

file(GLOB files "${ROOT}/src/${STAGE}/*.cpp" "${ROOT}/src/${STAGE}/*.hpp"
                "${ROOT}/include/pose6d/${STAGE}/*.hpp")
list(SORT files)
set(include_line "^[ \t]*#[ \t]*include[ \t]*[<\"]pose6d/([A-Za-z0-9_]+)/")
set(violations 0)
foreach(file IN LISTS files)
  file(STRINGS "${file}" includes REGEX "${include_line}")
  if(NOT includes)
    continue()
  endif()
  file(READ "${file}" content)
  file(RELATIVE_PATH shown "${ROOT}" "${file}")
  foreach(line IN LISTS includes)
    string(REGEX MATCH "${include_line}" ignored "${line}")
    set(used "${CMAKE_MATCH_1}")
    if(used IN_LIST allowed)
      continue()
    endif()
    # The line number: newlines before the line's first occurrence in the file.
    string(FIND "${content}" "${line}" offset)
    string(SUBSTRING "${content}" 0 ${offset} before)
    string(REGEX MATCHALL "\n" newlines "${before}")
    list(LENGTH newlines number)
    math(EXPR number "${number} + 1")
    string(REGEX MATCH "pose6d/[^>\"]*" header "${line}")
    message("${shown}:${number}: error: stage ${STAGE} includes \"${header}\", but ${used} is not "
            "among its declared dependencies (${declared}). Rule: a stage includes only its own "
            "headers and those of the stages in pose6d_add_stage(${STAGE} DEPENDS ...), each defined "
            "before it (docs/architecture.md, \"Build targets\").")
    math(EXPR violations "${violations} + 1")
  endforeach()
endforeach()

if(violations GREATER 0)
  message(FATAL_ERROR "stage ${STAGE}: ${violations} include(s) of undeclared stages")
endif()
