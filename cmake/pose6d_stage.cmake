# pose6d_add_stage(): one library target per stage of the data flow (docs/architecture.md,
# "Build targets"). A stage is the folder pair src/<stage> + include/pose6d/<stage>; it becomes
#
#   pose6d_<stage>  (ALIAS pose6d::<stage>, exported as pose6d::<stage>)  a static library, the one
#                   the executables link, so Release code is the same code as from one library;
#   an include-rule check run at build time before the library compiles: it fails when a file of the
#                   stage includes "pose6d/<other>/..." for a stage not in DEPENDS
#                   (cmake/check_stage_includes.cmake names the file, the line and the rule);
#   pose6d_<stage>_link_check  (with POSE6D_CHECK_STAGE_LINKS) a shared library holding the whole
#                   static library, linked with --no-undefined against DEPENDS and the third-party
#                   libraries only: a call into an undeclared stage or library fails the link.
#
#   pose6d_add_stage(<stage> [DEPENDS <stage>...] [PUBLIC <library>...] [PRIVATE <library>...])
#
# DEPENDS lists every pose6d stage the stage's files include, each defined (by an earlier call)
# before it: stages come in data-flow order, so the graph has no cycle. PUBLIC third-party
# libraries are those the stage's headers expose (Eigen), PRIVATE those only its sources use.
# A stage whose src/<stage> has no .cpp yet is skipped with a message, so that a stage can be
# declared before its first source lands; callers test `if(TARGET pose6d_<stage>)`.
# The sources are globbed per folder with CONFIGURE_DEPENDS: a new file lands in its stage's target
# without an edit here.

set(POSE6D_STAGES "")  # the stages defined so far, in order
set(POSE6D_STAGE_CHECK_DIR "${CMAKE_BINARY_DIR}/stage_checks")  # the checks' stamps and libraries
file(MAKE_DIRECTORY "${POSE6D_STAGE_CHECK_DIR}")
set(POSE6D_STAGE_INCLUDE_CHECK "${CMAKE_CURRENT_LIST_DIR}/check_stage_includes.cmake")

function(pose6d_add_stage stage)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS;PUBLIC;PRIVATE")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "pose6d_add_stage(${stage}): unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()
  foreach(dependency IN LISTS arg_DEPENDS)
    if(NOT dependency IN_LIST POSE6D_STAGES)
      message(FATAL_ERROR "pose6d_add_stage(${stage}): DEPENDS names '${dependency}', which is not "
        "a stage defined before ${stage} (defined so far: ${POSE6D_STAGES}). A stage depends only on "
        "the stages before it in the data flow (docs/architecture.md, \"Build targets\").")
    endif()
  endforeach()

  set(root "${PROJECT_SOURCE_DIR}")
  file(GLOB sources CONFIGURE_DEPENDS "${root}/src/${stage}/*.cpp")
  file(GLOB headers CONFIGURE_DEPENDS "${root}/src/${stage}/*.hpp" "${root}/include/pose6d/${stage}/*.hpp")
  if(NOT sources)
    message(STATUS "pose6d: src/${stage} has no sources, the ${stage} stage is not built")
    return()
  endif()

  # The include rule, checked whenever a file of the stage changes.
  string(JOIN "," allowed ${arg_DEPENDS})
  set(stamp "${POSE6D_STAGE_CHECK_DIR}/${stage}.includes.ok")
  add_custom_command(OUTPUT "${stamp}"
    COMMAND "${CMAKE_COMMAND}" -DROOT=${root} -DSTAGE=${stage} "-DDEPENDS=${allowed}"
            -P "${POSE6D_STAGE_INCLUDE_CHECK}"
    COMMAND "${CMAKE_COMMAND}" -E touch "${stamp}"
    DEPENDS ${sources} ${headers} "${POSE6D_STAGE_INCLUDE_CHECK}"
    COMMENT "Checking the includes of stage ${stage} (may use: ${allowed})"
    VERBATIM)
  add_custom_target(pose6d_${stage}_include_check DEPENDS "${stamp}")

  set(target pose6d_${stage})
  add_library(${target} STATIC ${sources} ${headers})
  add_library(pose6d::${stage} ALIAS ${target})
  add_dependencies(${target} pose6d_${stage}_include_check)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${root}/include> $<INSTALL_INTERFACE:include>)
  list(TRANSFORM arg_DEPENDS PREPEND pose6d_ OUTPUT_VARIABLE stage_targets)
  target_link_libraries(${target} PUBLIC ${stage_targets} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  target_compile_options(${target} PRIVATE ${POSE6D_WARNINGS})
  # PIC as the single library had it: the link check below reuses these very objects.
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${stage})

  if(POSE6D_CHECK_STAGE_LINKS)
    set(empty "${POSE6D_STAGE_CHECK_DIR}/empty.cpp")
    if(NOT EXISTS "${empty}")
      file(WRITE "${empty}" "// The stage link checks' only own source: their code is the stage's archive.\n")
    endif()
    add_library(${target}_link_check SHARED "${empty}")
    target_link_libraries(${target}_link_check PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${target}>")
    target_link_options(${target}_link_check PRIVATE LINKER:--no-undefined)
    set_target_properties(${target}_link_check PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY "${POSE6D_STAGE_CHECK_DIR}")
  endif()

  set(POSE6D_STAGES ${POSE6D_STAGES} ${stage} PARENT_SCOPE)
endfunction()
