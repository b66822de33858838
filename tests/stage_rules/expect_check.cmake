# Runs cmake/check_stage_includes.cmake on tests/stage_rules/fixture and checks its verdict:
#   cmake -DCHECK=<script> -DROOT=<fixture> -DSTAGE=<S> -DDEPENDS=<T1,T2> -DEXPECT=pass|fail
#         [-DEXPECTED=<file> -DEXPECT_COUNT=<n>] -P expect_check.cmake
# EXPECT=fail also requires every line of EXPECTED to appear in the check's output, so that the
# test fails when the check stops naming the file, the line or the rule, and exactly EXPECT_COUNT
# reported includes (no comment or allowed include among them).
execute_process(
  COMMAND "${CMAKE_COMMAND}" -DROOT=${ROOT} -DSTAGE=${STAGE} "-DDEPENDS=${DEPENDS}" -P "${CHECK}"
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(output "${out}${err}")
message("${output}")
if(EXPECT STREQUAL "pass")
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "expected stage ${STAGE} (DEPENDS ${DEPENDS}) to pass the include check; it failed")
  endif()
  return()
endif()
if(status EQUAL 0)
  message(FATAL_ERROR "expected stage ${STAGE} (DEPENDS ${DEPENDS}) to fail the include check; it passed")
endif()
file(STRINGS "${EXPECTED}" expected_lines)
foreach(line IN LISTS expected_lines)
  string(FIND "${output}" "${line}" found)
  if(found EQUAL -1)
    message(FATAL_ERROR "the include check's output lacks the line\n  ${line}")
  endif()
endforeach()
string(REGEX MATCHALL "error: stage" reports "${output}")
list(LENGTH reports count)
if(NOT count EQUAL EXPECT_COUNT)
  message(FATAL_ERROR "expected ${EXPECT_COUNT} reported includes, got ${count}")
endif()
