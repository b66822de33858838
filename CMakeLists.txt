cmake_minimum_required(VERSION 3.20)
project(pose6d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(POSE6D_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POSE6D_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(POSE6D_WITH_TORCH "Build the learn stage (libtorch); ON when Torch is found" ON)
option(POSE6D_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
set(POSE6D_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "The real test data (../shared/data); tests that need it skip when it is absent")

# Warnings are errors, for our code only (third-party headers are included as SYSTEM).
set(POSE6D_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror)

# Sanitizers (issue 6, scripts/sanitize.sh): POSE6D_SANITIZE=address,undefined or thread instruments
# everything defined below (library, CLI, tests, benchmarks), compile and link. A UB finding aborts
# (-fno-sanitize-recover) so that it fails the test that hit it, as ASan and TSan findings do.
set(POSE6D_SANITIZE "" CACHE STRING "Sanitizers: empty (none), address,undefined, address, undefined or thread")
if(POSE6D_SANITIZE)
  if(POSE6D_SANITIZE MATCHES "thread" AND POSE6D_SANITIZE MATCHES "address")
    message(FATAL_ERROR "POSE6D_SANITIZE: thread and address cannot be combined (got ${POSE6D_SANITIZE})")
  endif()
  set(POSE6D_SANITIZE_FLAGS -fsanitize=${POSE6D_SANITIZE} -fno-omit-frame-pointer)
  if(POSE6D_SANITIZE MATCHES "undefined")
    # GCC's "undefined" leaves out float-cast-overflow (a NaN or huge float converted to an int: pixel
    # and grid coordinates from bad points), which is the UB degenerate inputs reach most easily.
    list(APPEND POSE6D_SANITIZE_FLAGS -fsanitize=float-cast-overflow -fno-sanitize-recover=all)
  endif()
  add_compile_options(${POSE6D_SANITIZE_FLAGS})
  add_link_options(${POSE6D_SANITIZE_FLAGS})
  message(STATUS "pose6d: sanitizers ${POSE6D_SANITIZE}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc)
find_package(nlohmann_json 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

if(POSE6D_WITH_TORCH)
  find_package(Torch QUIET)
  if(NOT Torch_FOUND)
    message(STATUS "pose6d: libtorch not found, the learn stage is not built")
    set(POSE6D_WITH_TORCH OFF)
  endif()
endif()

# The library: one folder per stage of the data flow (docs/architecture.md).
set(POSE6D_STAGES core io geometry model synth segment estimate refine evaluate)
set(POSE6D_SOURCES)
foreach(stage IN LISTS POSE6D_STAGES)
  file(GLOB stage_sources CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/${stage}/*.cpp")
  list(APPEND POSE6D_SOURCES ${stage_sources})
endforeach()

add_library(pose6d ${POSE6D_SOURCES})
target_include_directories(pose6d PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_include_directories(pose6d SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pose6d
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json nanoflann::nanoflann)
target_compile_options(pose6d PRIVATE ${POSE6D_WARNINGS})
set_target_properties(pose6d PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The CLI: parses, calls the library, prints.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/apps/pose6d/*.cpp")
add_executable(pose6d_cli ${CLI_SOURCES})
set_target_properties(pose6d_cli PROPERTIES OUTPUT_NAME pose6d RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(pose6d_cli PRIVATE pose6d CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(pose6d_cli PRIVATE ${POSE6D_WARNINGS})

install(TARGETS pose6d pose6d_cli)
install(DIRECTORY include/pose6d DESTINATION include)

if(POSE6D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(POSE6D_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(POSE6D_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
