find_package(benchmark REQUIRED)
# One Google Benchmark program per bench/bench_*.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(source IN LISTS bench_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE pose6d::pose6d benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE POSE6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}" POSE6D_SHARED_DATA="${POSE6D_SHARED_DATA}")
  target_compile_options(${name} PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
endforeach()

# The learn stage's inference time (it links pose6d::learn, which the umbrella leaves out).
if(TARGET pose6d_learn)
  add_executable(learn_inference learn_inference.cpp)
  target_link_libraries(learn_inference PRIVATE pose6d::learn torch benchmark::benchmark)
  target_compile_options(learn_inference PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(learn_inference PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  # The networks' pose before and after the ICP refinement (learn/refine_pose.hpp) on a test split.
  add_executable(eval_pointnet_refine eval_pointnet_refine.cpp)
  target_link_libraries(eval_pointnet_refine PRIVATE pose6d::learn pose6d::pose6d CLI11::CLI11)
  target_compile_options(eval_pointnet_refine PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(eval_pointnet_refine PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  # The rotation network's error per class on a test split, scored from the ground truth.
  add_executable(learn_rotation_heads learn_rotation_heads.cpp)
  target_link_libraries(learn_rotation_heads PRIVATE pose6d::learn torch CLI11::CLI11)
  target_compile_options(learn_rotation_heads PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(learn_rotation_heads PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
endif()

# Accuracy evaluations (plain programs printing a table and a JSON line): bench/eval_*.cpp.
file(GLOB eval_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/eval_*.cpp")
list(FILTER eval_sources EXCLUDE REGEX "eval_pointnet_refine[.]cpp$")  # links the learn stage: above
foreach(source IN LISTS eval_sources)
  get_filename_component(name "${source}" NAME_WE)
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE pose6d::pose6d nlohmann_json::nlohmann_json)
  # bench_data.hpp's default folder, for the evaluations on the real models (eval_icp_basin).
  target_compile_definitions(${name} PRIVATE POSE6D_SHARED_DATA="${POSE6D_SHARED_DATA}")
  target_compile_options(${name} PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
endforeach()

# The PCL 1.13 peer of bench/compare_locate.py, only where PCL is installed
# (scripts/setup.sh --bench installs libpcl-dev): pose6d itself never needs PCL.
# segmentation pulls in PCL's 2d, whose optional VTK 9.1 breaks generation on Debian 12 (its VTK::mpi
# names MPI::MPI_C, which nothing defines); pcl_locate draws nothing, so VTK is not looked for.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL 1.13 QUIET COMPONENTS common segmentation search kdtree filters sample_consensus)
unset(CMAKE_DISABLE_FIND_PACKAGE_VTK)
if(PCL_FOUND)
  add_executable(pcl_locate pcl_locate.cpp)
  # PCL's headers are third-party: SYSTEM, so that our -Werror flags apply to our code only.
  target_include_directories(pcl_locate SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(pcl_locate PRIVATE pose6d::pose6d ${PCL_LIBRARIES} nlohmann_json::nlohmann_json)
  target_compile_options(pcl_locate PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(pcl_locate PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  message(STATUS "pose6d: PCL ${PCL_VERSION} found, building bench/pcl_locate")
else()
  message(STATUS "pose6d: PCL 1.13 not found, bench/pcl_locate (compare_locate.py's PCL peer) is not built")
endif()

# The soak test (scripts/soak.sh, docs/reliability.md): a plain program without Google Benchmark, so that it
# runs under valgrind or heaptrack with nothing but pose6d's own allocations in the way.
add_executable(soak_locate soak_locate.cpp)
target_link_libraries(soak_locate PRIVATE pose6d::pose6d)
target_compile_options(soak_locate PRIVATE ${POSE6D_WARNINGS})
set_target_properties(soak_locate PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")

# OpenCV 4.6 contrib's point-pair features (cv::ppf_match_3d), the peer of bench/compare_register_opencv.cpp,
# only where its surface_matching module is installed (Debian's libopencv-contrib-dev): pose6d itself never
# needs it.
find_package(OpenCV 4 QUIET COMPONENTS core surface_matching)
if(OpenCV_surface_matching_FOUND OR (OpenCV_FOUND AND TARGET opencv_surface_matching))
  add_executable(compare_register_opencv compare_register_opencv.cpp)
  target_include_directories(compare_register_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(compare_register_opencv PRIVATE pose6d::pose6d opencv_core opencv_surface_matching
                                                        nlohmann_json::nlohmann_json)
  target_compile_definitions(compare_register_opencv PRIVATE POSE6D_SHARED_DATA="${POSE6D_SHARED_DATA}")
  target_compile_options(compare_register_opencv PRIVATE ${POSE6D_WARNINGS})
  set_target_properties(compare_register_opencv PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bench")
  message(STATUS "pose6d: OpenCV surface_matching found, building bench/compare_register_opencv")
else()
  message(STATUS "pose6d: OpenCV's surface_matching (libopencv-contrib-dev) not found, bench/compare_register_opencv is not built")
endif()
