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
# Every test program waits for the CLI, which its CLI tests run (tests/CMakeLists.txt). The
# ThreadSanitizer stage (scripts/sanitize.sh) builds three programs that run no CLI test, so it
# turns this off and saves building the CLI under TSan (66 s of the 2-core CI machine).
option(POSE6D_TESTS_BUILD_CLI "Build the CLI before each test program (its CLI tests need it)" ON)
option(POSE6D_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(POSE6D_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
set(POSE6D_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "The real test data (../shared/data); tests that need it skip when it is absent")

# Warnings are errors, for our code only (third-party headers are included as SYSTEM).
set(POSE6D_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Werror)

# Unity build: each target's sources compiled eight to a translation unit, so that the heavy headers
# (Eigen, GoogleTest, OpenCV, libtorch) are parsed and their templates instantiated once per eight
# files instead of once per file. On the 2-core CI machine this is what keeps a fresh clone's
# `.ci/run` inside its budget (docs/reliability.md has the figures). The price: the names in each
# file's anonymous namespace share a translation unit with seven other files, so they must not
# collide (shared helpers live in one internal header per stage: src/io/text_tokens.hpp,
# src/synth/require.hpp, tests/synth/synth_fixtures.hpp). OFF gives the one-file-per-unit build,
# which also checks that every file includes what it uses.
option(POSE6D_UNITY_BUILD "Compile the sources in batches of eight (CMake's unity build)" ON)
if(POSE6D_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
  # GCC warns when a class in an included file has a member or base from an anonymous namespace
  # (-Wsubobject-linkage), which a unity build turns every .cpp into: the warning is about headers
  # shared between translation units, which these files are not.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND POSE6D_WARNINGS -Wno-subobject-linkage)
  endif()
endif()

# Sanitizers (scripts/sanitize.sh, docs/reliability.md): POSE6D_SANITIZE=address,undefined or thread instruments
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
    # Four of its checks are left out: together they doubled the ASan + UBSan compile time (an
    # Eigen-heavy test went from 43 s to 87 s, GCC 12, -O1), and ASan covers what they find here.
    # null (a member access or reference through a null pointer: the access itself faults, and ASan
    # reports the fault with its stack), object-size (ASan's bounds checks), alignment (x86-64 loads
    # misaligned scalars; the parsers copy bytes with memcpy, never cast a buffer to a wider type)
    # and vptr (dynamic types: the only polymorphic classes are the estimators). The fuzzers
    # (tests/fuzz, clang) keep the whole of -fsanitize=undefined.
    list(APPEND POSE6D_SANITIZE_FLAGS -fno-sanitize=null,object-size,alignment,vptr)
  endif()
  add_compile_options(${POSE6D_SANITIZE_FLAGS})
  add_link_options(${POSE6D_SANITIZE_FLAGS})
  message(STATUS "pose6d: sanitizers ${POSE6D_SANITIZE}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# features2d: the registration stage's RGB hypotheses run cv::SIFT (in features2d since OpenCV 4.4).
# Each stage links the modules it uses (io and evaluate: core, imgcodecs, imgproc).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc features2d)
set(POSE6D_OPENCV_IMAGE_LIBS opencv_core opencv_imgcodecs opencv_imgproc)
find_package(nlohmann_json 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# The library: one target per stage of the data flow, each linked only to the stages before it
# that it uses (docs/architecture.md, "Build targets"; cmake/pose6d_stage.cmake). A stage that
# includes a later or undeclared stage fails its include check; with POSE6D_CHECK_STAGE_LINKS, one
# that calls into one fails its link check. Sanitizer builds skip the link check: clang resolves
# the sanitizer runtime only in executables, so --no-undefined cannot hold for a shared library.
if(POSE6D_SANITIZE)
  set(check_links_default OFF)
else()
  set(check_links_default ON)
endif()
option(POSE6D_CHECK_STAGE_LINKS "Link every stage as a shared library with --no-undefined against its declared dependencies only" ${check_links_default})
include(cmake/pose6d_stage.cmake)

pose6d_add_stage(core PUBLIC Eigen3::Eigen)
pose6d_add_stage(io DEPENDS core PUBLIC nlohmann_json::nlohmann_json PRIVATE ${POSE6D_OPENCV_IMAGE_LIBS})
target_include_directories(pose6d_io SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
pose6d_add_stage(geometry DEPENDS core PRIVATE nanoflann::nanoflann)
pose6d_add_stage(model DEPENDS core io geometry)  # skipped until src/model has sources
# synth and evaluate read object models through the model stage once it is there.
set(model_stages "")
if(TARGET pose6d_model)
  set(model_stages geometry model)
endif()
pose6d_add_stage(synth DEPENDS core io geometry ${model_stages})
pose6d_add_stage(segment DEPENDS core PRIVATE Threads::Threads)
# refine before estimate: it needs only core and geometry, and the registration estimator will
# call its RANSAC and ICP (estimate then adds refine to its DEPENDS).
pose6d_add_stage(refine DEPENDS core geometry PRIVATE Threads::Threads)
# OpenCV is private to the stage: src/registration/sift.cpp runs cv::SIFT and its brute-force matcher.
pose6d_add_stage(registration DEPENDS core io geometry segment model synth refine
                 PRIVATE Threads::Threads opencv_core opencv_imgproc opencv_features2d)
target_include_directories(pose6d_registration SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
pose6d_add_stage(estimate DEPENDS core io geometry segment model refine registration)
# evaluate writes its PNG curves with OpenCV's drawing and codecs (src/evaluate/plot.cpp).
pose6d_add_stage(evaluate DEPENDS core io synth ${model_stages} PRIVATE ${POSE6D_OPENCV_IMAGE_LIBS})
target_include_directories(pose6d_evaluate SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# learn: the PointNet networks of [PointNetGrasp] sections 3.4-3.5, trained and run with Debian's CPU
# libtorch (libtorch-dev 1.13, TorchConfig.cmake in /usr/lib/x86_64-linux-gnu/cmake/Torch). Optional:
# on by default when libtorch is found; without it everything else builds. Off under the
# sanitizers: libtorch is not instrumented (ASan reports its allocations across the boundary) and
# its OpenMP thread pool is invisible to TSan, which would report races in code it cannot see.
# torch stays private: the stage's public headers are torch-free, so only its own sources pay for
# torch's headers.
if(NOT POSE6D_SANITIZE)
  find_package(Torch QUIET)
endif()
if(Torch_FOUND AND NOT POSE6D_SANITIZE)
  set(torch_default ON)
else()
  set(torch_default OFF)
endif()
option(POSE6D_TORCH "Build the learn stage (PointNet with libtorch)" ${torch_default})
if(POSE6D_TORCH)
  if(POSE6D_SANITIZE)
    message(FATAL_ERROR "POSE6D_TORCH=ON cannot be combined with POSE6D_SANITIZE (libtorch is not instrumented)")
  endif()
  if(NOT Torch_FOUND)
    message(FATAL_ERROR "POSE6D_TORCH=ON but libtorch was not found: install libtorch-dev (scripts/setup.sh)")
  endif()
  # evaluate: the learning-curve PNG; estimate: the "pointnet" method runs the plane locator's objects
  # through the networks and joins estimate's registry at start-up (learn/pointnet_method.hpp);
  # refine: the networks' pose refined by ICP against the object's points (learn/refine_pose.hpp).
  pose6d_add_stage(learn DEPENDS core io geometry model segment synth estimate refine evaluate PRIVATE torch)
  # --model's default: the shipped model in the source tree (docs/learn.md "The shipped model").
  target_compile_definitions(pose6d_learn PRIVATE POSE6D_DEFAULT_MODEL_DIR="${CMAKE_SOURCE_DIR}/models/pointnet")
else()
  message(STATUS "pose6d: the learn stage is skipped (POSE6D_TORCH=OFF; it needs libtorch-dev and no "
                 "sanitizer: Torch found: ${Torch_FOUND}, POSE6D_SANITIZE: '${POSE6D_SANITIZE}')")
endif()

# The umbrella pose6d::pose6d: every stage but learn, for the CLI, the tests and the benchmarks.
# learn stays out: libtorch's CMake targets link libtorch_cpu with --no-as-needed (so that its
# operators register), so every program linking the umbrella would load it, seconds at start-up,
# whether it calls the learn stage or not. Programs that use it link pose6d::learn.
add_library(pose6d INTERFACE)
add_library(pose6d::pose6d ALIAS pose6d)
list(TRANSFORM POSE6D_STAGES PREPEND pose6d_ OUTPUT_VARIABLE POSE6D_STAGE_TARGETS)
set(umbrella_targets ${POSE6D_STAGE_TARGETS})
list(REMOVE_ITEM umbrella_targets pose6d_learn)
target_link_libraries(pose6d INTERFACE ${umbrella_targets})

# The CLI: parses, calls the library, prints.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/apps/pose6d/*.cpp")
add_executable(pose6d_cli ${CLI_SOURCES})
set_target_properties(pose6d_cli PROPERTIES OUTPUT_NAME pose6d RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(pose6d_cli PRIVATE pose6d::pose6d CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(pose6d_cli PRIVATE ${POSE6D_WARNINGS})
target_compile_definitions(pose6d_cli PRIVATE POSE6D_VERSION="${PROJECT_VERSION}")
# pose6d-learn: the program that `pose6d train`, `pose6d estimate --method pointnet` and `pose6d locate
# --classify` run (apps/pose6d_learn), the only program linking the learn stage: libtorch takes
# seconds to load (its operator registry), and the other commands start without it. It compiles
# pose6d's estimate and locate commands too, with the pointnet method registered.
if(TARGET pose6d_learn)
  file(GLOB LEARN_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/apps/pose6d_learn/*.cpp")
  add_executable(pose6d_learn_cli ${LEARN_CLI_SOURCES} "${CMAKE_SOURCE_DIR}/apps/pose6d/cmd_estimate.cpp"
                                  "${CMAKE_SOURCE_DIR}/apps/pose6d/cmd_locate.cpp")
  set_target_properties(pose6d_learn_cli PROPERTIES OUTPUT_NAME pose6d-learn RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
  target_include_directories(pose6d_learn_cli PRIVATE "${CMAKE_SOURCE_DIR}/apps/pose6d")  # commands.hpp, progress.hpp, run_cli.hpp
  target_link_libraries(pose6d_learn_cli PRIVATE pose6d::learn pose6d::pose6d torch CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_options(pose6d_learn_cli PRIVATE ${POSE6D_WARNINGS})
  add_dependencies(pose6d_cli pose6d_learn_cli)  # whatever builds the CLI builds its learn program
endif()

# Installed (docs/architecture.md, "Package"): the stage libraries and the umbrella (export set
# pose6dTargets, namespace pose6d::, so pose6d::core ... pose6d::pose6d as in this build), the
# headers, the CLI, and the package config that finds the third-party libraries again.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(POSE6D_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/pose6d")
install(TARGETS ${POSE6D_STAGE_TARGETS} pose6d EXPORT pose6dTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS pose6d_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET pose6d_learn_cli)
  install(TARGETS pose6d_learn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY include/pose6d DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT pose6dTargets NAMESPACE pose6d:: DESTINATION ${POSE6D_CMAKE_DIR})
# The config finds libtorch again when the learn stage is part of the package (its private link).
if(TARGET pose6d_learn)
  set(POSE6D_PACKAGE_HAS_LEARN ON)
else()
  set(POSE6D_PACKAGE_HAS_LEARN OFF)
endif()
configure_package_config_file(cmake/pose6dConfig.cmake.in "${CMAKE_BINARY_DIR}/pose6dConfig.cmake"
  INSTALL_DESTINATION ${POSE6D_CMAKE_DIR})
# 0.x: a minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file("${CMAKE_BINARY_DIR}/pose6dConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/pose6dConfig.cmake" "${CMAKE_BINARY_DIR}/pose6dConfigVersion.cmake"
  DESTINATION ${POSE6D_CMAKE_DIR})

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

# The ROS 1 node pose6d_node (ros1/, docs/ros.md): on by default when Debian's ROS 1 development
# packages are found (scripts/setup.sh installs them), found by pkg-config: Debian ships ROS as plain
# -dev packages, not a catkin workspace. Off under the sanitizers (scripts/sanitize.sh): the ROS
# libraries are not instrumented, and the node only converts messages and calls the library, whose
# code the sanitized tests run. The library never includes ROS.
set(POSE6D_ROS1_MODULES roscpp tf2_ros message_filters sensor_msgs geometry_msgs visualization_msgs std_msgs)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND AND NOT POSE6D_SANITIZE)
  pkg_check_modules(POSE6D_ROS1_DEPS QUIET IMPORTED_TARGET ${POSE6D_ROS1_MODULES})
endif()
if(POSE6D_ROS1_DEPS_FOUND AND NOT POSE6D_SANITIZE)
  set(ros_default ON)
else()
  set(ros_default OFF)
endif()
option(POSE6D_ROS "Build the ROS 1 node pose6d_node (ros1/)" ${ros_default})
if(POSE6D_ROS)
  if(NOT POSE6D_ROS1_DEPS_FOUND)
    message(FATAL_ERROR "POSE6D_ROS=ON but the ROS 1 packages were not found by pkg-config (${POSE6D_ROS1_MODULES}): "
                        "install them with scripts/setup.sh")
  endif()
  add_subdirectory(ros1)
else()
  message(STATUS "pose6d: the ROS node pose6d_node is skipped (POSE6D_ROS=OFF; it needs Debian's ROS 1 packages, "
                 "scripts/setup.sh, and no sanitizer: found: '${POSE6D_ROS1_DEPS_FOUND}', POSE6D_SANITIZE: '${POSE6D_SANITIZE}')")
endif()

# The Python module pose6d (python/CMakeLists.txt): on by default when pybind11 and Python 3 (the
# interpreter and its development files) are found. The system /usr/bin/python3 is preferred, as
# Debian's python3-numpy and python3-open3d belong to it (not to a pyenv python first on PATH).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
# Not under the sanitizers: an instrumented extension needs the sanitizer's runtime loaded before
# the interpreter (LD_PRELOAD), which a plain `python3` does not do; the bindings only call the
# library, whose code the sanitized C++ tests run.
if(Python_FOUND AND pybind11_FOUND AND NOT POSE6D_SANITIZE)
  set(python_default ON)
else()
  set(python_default OFF)
endif()
option(POSE6D_PYTHON "Build the Python module pose6d (pybind11)" ${python_default})
if(POSE6D_PYTHON)
  add_subdirectory(python)
else()
  message(STATUS "pose6d: the Python module is not built (POSE6D_PYTHON=OFF; it needs pybind11-dev and "
                 "python3-dev, and no sanitizer: Python found: ${Python_FOUND}, pybind11 found: "
                 "${pybind11_FOUND}, POSE6D_SANITIZE: '${POSE6D_SANITIZE}')")
endif()
