# The stage include rule (cmake/check_stage_includes.cmake), which the build runs before every
# stage compiles, on a fixture tree: it must reject a stage reaching later stages, naming the file,
# the line and the rule, and accept a stage that uses only its declared dependencies.
set(check "${PROJECT_SOURCE_DIR}/cmake/check_stage_includes.cmake")
set(fixture "${CMAKE_CURRENT_SOURCE_DIR}/fixture")
add_test(NAME stage_rules.later_stage_include_fails_naming_file_line_and_rule
  COMMAND "${CMAKE_COMMAND}" -DCHECK=${check} -DROOT=${fixture} -DSTAGE=segment -DDEPENDS=core
          -DEXPECT=fail -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/segment_uses_later_stages.expected -DEXPECT_COUNT=2
          -P "${CMAKE_CURRENT_SOURCE_DIR}/expect_check.cmake")
add_test(NAME stage_rules.declared_dependencies_pass
  COMMAND "${CMAKE_COMMAND}" -DCHECK=${check} -DROOT=${fixture} -DSTAGE=estimate -DDEPENDS=core,segment
          -DEXPECT=pass -P "${CMAKE_CURRENT_SOURCE_DIR}/expect_check.cmake")
# The same estimate file without segment declared: the one include of segment is the violation.
add_test(NAME stage_rules.undeclared_earlier_stage_fails
  COMMAND "${CMAKE_COMMAND}" -DCHECK=${check} -DROOT=${fixture} -DSTAGE=estimate -DDEPENDS=core
          -DEXPECT=fail -DEXPECTED=${CMAKE_CURRENT_SOURCE_DIR}/estimate_without_segment.expected -DEXPECT_COUNT=1
          -P "${CMAKE_CURRENT_SOURCE_DIR}/expect_check.cmake")
