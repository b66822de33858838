# libFuzzer targets for every parser (docs/reliability.md). Built only with -DPOSE6D_FUZZ=ON and clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz/fuzz -DPOSE6D_FUZZ=ON
# tests/fuzz/run_fuzz.sh configures, builds, makes the seed corpora and runs every target.
#
# The readers are compiled here a second time, into pose6d_fuzz_io, with coverage instrumentation
# for libFuzzer and AddressSanitizer + UndefinedBehaviorSanitizer: the sources of the core and io
# stage targets (io depends on core only), taken from those targets so that a file added to either
# stage is fuzzed too. Third-party code (OpenCV's decoders, the C++ library) is linked uninstrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "pose6d: POSE6D_FUZZ needs clang (libFuzzer); the fuzz targets are not built with "
                  "${CMAKE_CXX_COMPILER_ID}. Configure with CC=clang CXX=clang++.")
  return()
endif()

set(POSE6D_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

get_target_property(fuzz_core_sources pose6d_core SOURCES)
get_target_property(fuzz_io_sources pose6d_io SOURCES)
add_library(pose6d_fuzz_io STATIC ${fuzz_core_sources} ${fuzz_io_sources})
target_include_directories(pose6d_fuzz_io PUBLIC "${CMAKE_SOURCE_DIR}/include")
target_include_directories(pose6d_fuzz_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pose6d_fuzz_io
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads)
target_compile_options(pose6d_fuzz_io PRIVATE ${POSE6D_WARNINGS} ${POSE6D_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link)
target_link_options(pose6d_fuzz_io INTERFACE ${POSE6D_FUZZ_SANITIZERS})

# One target per parser; fuzz_bop_json.cpp is built once per BOP JSON file.
set(POSE6D_FUZZ_TARGETS)
function(pose6d_fuzz_target name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE pose6d_fuzz_io)
  target_compile_options(${name} PRIVATE ${POSE6D_WARNINGS} ${POSE6D_FUZZ_SANITIZERS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(POSE6D_FUZZ_TARGETS ${POSE6D_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

foreach(parser pcd ply obj image camera_json pose_json results_csv lzf)
  pose6d_fuzz_target(fuzz_${parser} fuzz_${parser}.cpp)
endforeach()
set(bop_files scene_camera scene_gt scene_gt_info models_info targets)
foreach(index RANGE 1 5)
  math(EXPR position "${index} - 1")
  list(GET bop_files ${position} file)
  pose6d_fuzz_target(fuzz_${file} fuzz_bop_json.cpp)
  target_compile_definitions(fuzz_${file} PRIVATE POSE6D_FUZZ_BOP_FILE=${index})
endforeach()

# Writes the seed corpora from ../shared/data (small valid files made with pose6d's writers, and
# the first bytes of the real ones); not a fuzz target, so no libFuzzer main.
add_executable(pose6d_fuzz_seeds make_seeds.cpp)
target_link_libraries(pose6d_fuzz_seeds PRIVATE pose6d_fuzz_io)
target_compile_options(pose6d_fuzz_seeds PRIVATE ${POSE6D_WARNINGS} ${POSE6D_FUZZ_SANITIZERS})

add_custom_target(pose6d_fuzz DEPENDS ${POSE6D_FUZZ_TARGETS} pose6d_fuzz_seeds)
