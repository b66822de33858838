find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per stage folder (tests/<stage>/*.cpp), each test case registered with CTest.
# tests/support is their shared helper code; tests/fuzz holds the libFuzzer targets, built by
# tests/fuzz/CMakeLists.txt only with POSE6D_FUZZ=ON and clang; tests/stage_rules checks the build's
# include rule (cmake/check_stage_includes.cmake) on a fixture tree; tests/package installs the build
# and builds examples/cpp against the prefix. Every program links the
# umbrella pose6d::pose6d: the static stage libraries contribute only the objects it uses.
# Tests reach the real data through POSE6D_SHARED_DATA and the CLI through POSE6D_CLI.
# A test suite whose name ends in "Slow" (`TEST(RealScenesSlow, ...)`, ctest name `RealScenesSlow.*`)
# runs whole real scenes or datasets through a pipeline: the normal build runs it, the sanitizer
# stage leaves it out (scripts/sanitize.sh, `ctest --exclude-regex 'Slow\.'`).
file(GLOB test_stages LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(stage IN LISTS test_stages)
  if(NOT IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${stage}" OR stage MATCHES "^(support|fuzz|stage_rules|package)$")
    continue()
  endif()
  # A stage left out of the build (learn without libtorch) has no tests to build either.
  if(stage STREQUAL "learn" AND NOT TARGET pose6d_learn)
    continue()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp")
  if(NOT sources)
    continue()
  endif()
  set(target test_${stage})
  add_executable(${target} ${sources} "${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp")
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
  target_link_libraries(${target} PRIVATE pose6d::pose6d GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_options(${target} PRIVATE ${POSE6D_WARNINGS})
  target_compile_definitions(${target} PRIVATE
    POSE6D_SHARED_DATA="${POSE6D_SHARED_DATA}"
    POSE6D_CLI="$<TARGET_FILE:pose6d_cli>"
    POSE6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(POSE6D_TESTS_BUILD_CLI)
    add_dependencies(${target} pose6d_cli)
  endif()
  if(stage STREQUAL "learn")
    # One ctest entry for the whole program: every process that links libtorch spends about 0.8 s
    # CPU loading it, so one entry per case cost about 90 s of the serial test run for 16 s of tests.
    add_test(NAME learn.all COMMAND ${target})
    set_tests_properties(learn.all PROPERTIES TIMEOUT 300)
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# test_learn links the learn stage, which the umbrella leaves out (CMakeLists.txt says why), and
# checks the network's own pieces (src/learn/pointnet_net.hpp), which take torch.
if(TARGET test_learn)
  target_link_libraries(test_learn PRIVATE pose6d::learn torch)
  target_include_directories(test_learn PRIVATE "${CMAKE_SOURCE_DIR}/src/learn")
endif()

add_subdirectory(stage_rules)
# The package test installs the build and links a program of its own against it: instrumented
# libraries would need the sanitizer's flags in that program too, which the exported targets do not
# carry (a user's build is not sanitized), so the sanitized builds leave it out.
if(NOT POSE6D_SANITIZE)
  add_subdirectory(package)
endif()
