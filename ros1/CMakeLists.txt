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
set_target_properties(pose6d_ros1 PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the nodelet plugin too

# The node lands in the build's ros1 folder next to a copy of package.xml, so that folder is the ROS
# package "pose6d" for roslaunch (ROS_PACKAGE_PATH=build/ros1; no catkin workspace).
add_executable(pose6d_node node/main.cpp)
set_target_properties(pose6d_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
configure_file(package.xml "${CMAKE_CURRENT_BINARY_DIR}/package.xml" COPYONLY)
target_link_libraries(pose6d_node PRIVATE pose6d_ros1)
target_compile_options(pose6d_node PRIVATE ${POSE6D_WARNINGS})
install(TARGETS pose6d_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# pose6d/PoseNodelet (node/nodelet.cpp): the same node as a nodelet plugin, when Debian's nodelet and
# pluginlib development packages are there. pluginlib finds it through package.xml's export of
# nodelet_plugins.xml, whose library path is relative to the package folder: the plugin, its
# description and package.xml sit together in the build's ros1 folder.
# Found by hand: Debian's nodelet.pc requires a pluginlib.pc that no Debian package ships.
find_path(POSE6D_NODELET_INCLUDE_DIR nodelet/nodelet.h)
find_path(POSE6D_PLUGINLIB_INCLUDE_DIR pluginlib/class_list_macros.hpp PATH_SUFFIXES pluginlib)
find_path(POSE6D_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
# Debian's class_loader 2 loads libraries with ROS 2's rcpputils (and rcutils under it).
find_path(POSE6D_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(POSE6D_RCUTILS_INCLUDE_DIR rcutils/allocator.h PATH_SUFFIXES rcutils)
find_library(POSE6D_NODELET_LIBRARY nodeletlib)
find_library(POSE6D_CLASS_LOADER_LIBRARY class_loader)
find_library(POSE6D_CONSOLE_BRIDGE_LIBRARY console_bridge)
if(POSE6D_NODELET_INCLUDE_DIR AND POSE6D_PLUGINLIB_INCLUDE_DIR AND POSE6D_CLASS_LOADER_INCLUDE_DIR AND
   POSE6D_RCPPUTILS_INCLUDE_DIR AND POSE6D_RCUTILS_INCLUDE_DIR AND POSE6D_NODELET_LIBRARY AND POSE6D_CLASS_LOADER_LIBRARY
   AND POSE6D_CONSOLE_BRIDGE_LIBRARY)
  add_library(pose6d_nodelet MODULE node/nodelet.cpp)
  set_target_properties(pose6d_nodelet PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" PREFIX "lib")
  target_include_directories(pose6d_nodelet SYSTEM PRIVATE "${POSE6D_NODELET_INCLUDE_DIR}" "${POSE6D_PLUGINLIB_INCLUDE_DIR}"
                             "${POSE6D_CLASS_LOADER_INCLUDE_DIR}" "${POSE6D_RCPPUTILS_INCLUDE_DIR}" "${POSE6D_RCUTILS_INCLUDE_DIR}")
  target_link_libraries(pose6d_nodelet PRIVATE pose6d_ros1 "${POSE6D_NODELET_LIBRARY}" "${POSE6D_CLASS_LOADER_LIBRARY}"
                        "${POSE6D_CONSOLE_BRIDGE_LIBRARY}")
  target_compile_options(pose6d_nodelet PRIVATE ${POSE6D_WARNINGS})
  configure_file(nodelet_plugins.xml "${CMAKE_CURRENT_BINARY_DIR}/nodelet_plugins.xml" COPYONLY)
else()
  message(STATUS "pose6d: the nodelet pose6d/PoseNodelet is skipped (no nodelet/nodelet.h, pluginlib, libnodeletlib, "
                 "libclass_loader or libconsole_bridge: Debian's libnodeletlib-dev and pluginlib-dev, installed by "
                 "scripts/setup.sh)")
endif()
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
  if(TARGET pose6d_nodelet)
    # The nodelet's case runs Debian's standalone loader (libnodeletlib-tools) on the build's package.
    target_compile_definitions(test_ros1 PRIVATE POSE6D_NODELET_LOADER="/usr/lib/nodelet/nodelet"
                               POSE6D_ROS_PACKAGE_DIR="${CMAKE_CURRENT_BINARY_DIR}")
    add_dependencies(test_ros1 pose6d_nodelet)
  endif()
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
