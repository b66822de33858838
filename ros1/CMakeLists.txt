# pose6d_node: the ROS 1 adapter (docs/ros.md). A thin layer over the library, which stays ROS-free:
# only this folder includes ROS headers. ROS 1 from Debian 12's packages (scripts/setup.sh), found
# through pkg-config by the top-level CMakeLists.txt (PkgConfig::POSE6D_ROS1_DEPS).

# The adapter's code as a library, so that the node, its nodelet-free tools and the tests share it.
add_library(pose6d_ros1 STATIC
  node/frame_from_messages.cpp
  node/messages_from_result.cpp
  node/node_params.cpp
  node/pose_node.cpp)
target_include_directories(pose6d_ros1 PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/node")
target_link_libraries(pose6d_ros1 PUBLIC pose6d::pose6d PkgConfig::POSE6D_ROS1_DEPS nlohmann_json::nlohmann_json Threads::Threads)
target_compile_options(pose6d_ros1 PRIVATE ${POSE6D_WARNINGS})

# The node lands in the build's ros1 folder next to a copy of package.xml, so that folder is the ROS
# package "pose6d" for roslaunch (ROS_PACKAGE_PATH=build/ros1; no catkin workspace).
add_executable(pose6d_node node/main.cpp)
set_target_properties(pose6d_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
configure_file(package.xml "${CMAKE_CURRENT_BINARY_DIR}/package.xml" COPYONLY)
target_link_libraries(pose6d_node PRIVATE pose6d_ros1)
target_compile_options(pose6d_node PRIVATE ${POSE6D_WARNINGS})
install(TARGETS pose6d_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY launch rviz DESTINATION ${CMAKE_INSTALL_DATADIR}/pose6d/ros1)

# pose6d_ros_stream: publishes depth frames at a rate and reports the node's ~stats (bench/ros_latency.sh).
add_executable(pose6d_ros_stream tools/stream_frames.cpp)
set_target_properties(pose6d_ros_stream PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}")
target_link_libraries(pose6d_ros_stream PRIVATE pose6d_ros1 CLI11::CLI11)
target_compile_options(pose6d_ros_stream PRIVATE ${POSE6D_WARNINGS})

if(POSE6D_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # One program, one ctest entry (ros1.all): every case talks to one rosmaster, which the program
  # starts on 127.0.0.1 at a free port (about a second), and each case starts its own node.
  file(GLOB ros_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test/*.cpp")
  add_executable(test_ros1 ${ros_test_sources} "${CMAKE_SOURCE_DIR}/tests/support/test_support.cpp")
  target_include_directories(test_ros1 PRIVATE "${CMAKE_SOURCE_DIR}/tests/support")
  target_link_libraries(test_ros1 PRIVATE pose6d_ros1 GTest::gtest GTest::gtest_main)
  target_compile_options(test_ros1 PRIVATE ${POSE6D_WARNINGS})
  target_compile_definitions(test_ros1 PRIVATE
    POSE6D_SHARED_DATA="${POSE6D_SHARED_DATA}"
    POSE6D_CLI="$<TARGET_FILE:pose6d_cli>"
    POSE6D_NODE="$<TARGET_FILE:pose6d_node>"
    POSE6D_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(test_ros1 pose6d_cli pose6d_node)
  add_test(NAME ros1.all COMMAND test_ros1)
  set_tests_properties(ros1.all PROPERTIES TIMEOUT 300)
  # The launch file resolves: roslaunch finds the package and prints the node's command line with the
  # D435 topics (no master needed).
  add_test(NAME ros1.launch_file
           COMMAND roslaunch --args /pose6d_node "${CMAKE_CURRENT_SOURCE_DIR}/launch/pose6d_d435.launch")
  set_tests_properties(ros1.launch_file PROPERTIES
    ENVIRONMENT "ROS_PACKAGE_PATH=${CMAKE_CURRENT_BINARY_DIR};ROS_HOME=${CMAKE_CURRENT_BINARY_DIR}/ros_home"
    PASS_REGULAR_EXPRESSION "pose6d_node.*depth/image_raw:=/camera/aligned_depth_to_color/image_raw"
    TIMEOUT 60)
endif()
